#include "binpick/sim/barcode.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace binpick::sim {

namespace {

bool all_digits(const std::string& text) {
  return std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// EAN left-hand odd parity (L) patterns; R is their complement and G the reversed R.
constexpr std::array<const char*, 10> kEanL = {"0001101", "0011001", "0010011", "0111101", "0100011",
                                               "0110001", "0101111", "0111011", "0110111", "0001011"};
// Which of the six left digits use G, set by the first (implicit) digit.
constexpr std::array<const char*, 10> kEanParity = {"LLLLLL", "LLGLGG", "LLGGLG", "LLGGGL", "LGLLGG",
                                                    "LGGLLG", "LGGGLL", "LGLGLG", "LGLGGL", "LGGLGL"};

void append(std::vector<bool>& modules, const char* bits) {
  for (const char* c = bits; *c; ++c) modules.push_back(*c == '1');
}

// Code 128 symbol widths (bar, space, bar, space, bar, space) for values 0..106; 106 is the stop (7 elements).
constexpr std::array<const char*, 107> kCode128 = {
    "212222", "222122", "222221", "121223", "121322", "131222", "122213", "122312", "132212", "221213", "221312",
    "231212", "112232", "122132", "122231", "113222", "123122", "123221", "223211", "221132", "221231", "213212",
    "223112", "312131", "311222", "321122", "321221", "312212", "322112", "322211", "212123", "212321", "232121",
    "111323", "131123", "131321", "112313", "132113", "132311", "211313", "231113", "231311", "112133", "112331",
    "132131", "113123", "113321", "133121", "313121", "211331", "231131", "213113", "213311", "213131", "311123",
    "311321", "331121", "312113", "312311", "332111", "314111", "221411", "431111", "111224", "111422", "121124",
    "121421", "141122", "141221", "112214", "112412", "122114", "122411", "142112", "142211", "241211", "221114",
    "413111", "241112", "134111", "111242", "121142", "121241", "114212", "124112", "124211", "411212", "421112",
    "421211", "212141", "214121", "412121", "111143", "111341", "131141", "114113", "114311", "411113", "411311",
    "113141", "114131", "311141", "411131", "211412", "211214", "211232", "2331112"};
constexpr int kStartB = 104;
constexpr int kStartC = 105;
constexpr int kCodeB = 100;  // switch to set B (from C)
constexpr int kCodeC = 99;   // switch to set C (from B)
constexpr int kStop = 106;

void append_widths(std::vector<bool>& modules, const char* widths) {
  bool bar = true;
  for (const char* w = widths; *w; ++w, bar = !bar)
    modules.insert(modules.end(), static_cast<std::size_t>(*w - '0'), bar);
}

}  // namespace

char ean13_check_digit(const std::string& digits) {
  if (digits.size() != 12 || !all_digits(digits)) throw std::invalid_argument("EAN-13 needs 12 digits: " + digits);
  int sum = 0;
  for (std::size_t i = 0; i < 12; ++i) sum += (digits[i] - '0') * (i % 2 == 0 ? 1 : 3);
  return static_cast<char>('0' + (10 - sum % 10) % 10);
}

std::vector<bool> encode_ean13(const std::string& digits) {
  if (digits.size() != 13 || !all_digits(digits)) throw std::invalid_argument("EAN-13 needs 13 digits: " + digits);
  if (ean13_check_digit(digits.substr(0, 12)) != digits[12]) {
    throw std::invalid_argument("EAN-13 check digit is wrong: " + digits);
  }
  std::vector<bool> modules;
  append(modules, "101");
  const char* parity = kEanParity[static_cast<std::size_t>(digits[0] - '0')];
  for (std::size_t i = 1; i <= 6; ++i) {
    const std::string l = kEanL[static_cast<std::size_t>(digits[i] - '0')];
    if (parity[i - 1] == 'L') {
      append(modules, l.c_str());
    } else {
      for (auto it = l.rbegin(); it != l.rend(); ++it) modules.push_back(*it == '0');  // G: reversed complement
    }
  }
  append(modules, "01010");
  for (std::size_t i = 7; i <= 12; ++i) {
    for (char c : std::string(kEanL[static_cast<std::size_t>(digits[i] - '0')])) modules.push_back(c == '0');
  }
  append(modules, "101");
  return modules;
}

std::vector<bool> encode_code128(const std::string& text) {
  if (text.empty()) throw std::invalid_argument("Code 128 needs at least one character");
  for (char c : text) {
    if (c < 32 || c > 126) throw std::invalid_argument("Code 128 set B cannot encode: " + text);
  }
  // Set C packs two digits per symbol; used for the longest even digit runs.
  std::vector<int> values;
  int set = 0;
  std::size_t i = 0;
  auto digit_run = [&](std::size_t from) {
    std::size_t n = 0;
    while (from + n < text.size() && text[from + n] >= '0' && text[from + n] <= '9') ++n;
    return n;
  };
  auto use_set = [&](int wanted) {
    if (set == wanted) return;
    values.push_back(set == 0 ? (wanted == 'C' ? kStartC : kStartB) : (wanted == 'C' ? kCodeC : kCodeB));
    set = wanted;
  };
  while (i < text.size()) {
    const std::size_t run = digit_run(i);
    const bool whole_text_digits = i == 0 && run == text.size() && run % 2 == 0;
    if (run >= 4 || whole_text_digits) {
      if (run % 2 == 1) {
        // An odd run: its first digit goes in set B, the even rest in set C.
        use_set('B');
        values.push_back(text[i] - 32);
        ++i;
        continue;
      }
      use_set('C');
      for (std::size_t end = i + run; i < end; i += 2) values.push_back((text[i] - '0') * 10 + (text[i + 1] - '0'));
      continue;
    }
    use_set('B');
    values.push_back(text[i] - 32);
    ++i;
  }
  int checksum = values[0];
  for (std::size_t k = 1; k < values.size(); ++k) checksum += values[k] * static_cast<int>(k);
  values.push_back(checksum % 103);
  values.push_back(kStop);
  std::vector<bool> modules;
  for (int value : values) append_widths(modules, kCode128[static_cast<std::size_t>(value)]);
  return modules;
}

namespace {
constexpr int kQuietModules = 11;  ///< each side of the bars
constexpr int kTextModules = 12;   ///< height of the human-readable line
}  // namespace

cv::Size barcode_label_size(std::size_t module_count, int pixels_per_module, double bar_height_modules) {
  const int bars = static_cast<int>(bar_height_modules * pixels_per_module);
  return {(static_cast<int>(module_count) + 2 * kQuietModules) * pixels_per_module,
          bars + (kTextModules + 6) * pixels_per_module};
}

cv::Mat draw_barcode_label(const std::vector<bool>& modules, const std::string& text, int pixels_per_module,
                           double bar_height_modules) {
  const int quiet = kQuietModules;
  const int text_modules = kTextModules;
  const cv::Size label_size = barcode_label_size(modules.size(), pixels_per_module, bar_height_modules);
  const int width = label_size.width;
  const int bars = static_cast<int>(bar_height_modules * pixels_per_module);
  cv::Mat label(label_size, CV_8UC1, cv::Scalar(250));
  for (std::size_t m = 0; m < modules.size(); ++m) {
    if (!modules[m]) continue;
    const int x = (quiet + static_cast<int>(m)) * pixels_per_module;
    cv::rectangle(label, cv::Rect(x, 3 * pixels_per_module, pixels_per_module, bars), cv::Scalar(15), cv::FILLED);
  }
  const double scale = text_modules * pixels_per_module / 30.0;
  int baseline = 0;
  const cv::Size size =
      cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, std::max(1, pixels_per_module), &baseline);
  cv::putText(label, text, {(width - size.width) / 2, bars + (text_modules + 4) * pixels_per_module},
              cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(20), std::max(1, pixels_per_module), cv::LINE_AA);
  return label;
}

}  // namespace binpick::sim
