#include "binpick/sim/barcode.hpp"

#include "sim_test_support.hpp"
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "binpick/cell/barcode.hpp"
#include "binpick/sim/world.hpp"

namespace binpick::sim {
namespace {

using testing::noiseless;
using testing::upright_box;

// ZBar scans rows and columns only, so a code turned more than ~15 degrees is
// missed: the cell's decoder on the image turned in 30 degree steps, every code
// of every angle kept (decode_barcodes_any_angle stops at the first angle that reads one).
std::vector<std::string> decode(const cv::Mat& image) {
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = image;
  }
  std::vector<std::string> found;
  for (double angle = 0.0; angle < 180.0; angle += 30.0) {
    cv::Mat turned;  // never the input's buffer: warpAffine cannot work in place
    if (angle == 0.0) {
      turned = grey;
    } else {
      const cv::Mat rotation = cv::getRotationMatrix2D(cv::Point2f(grey.cols / 2.0f, grey.rows / 2.0f), angle, 1.0);
      cv::warpAffine(grey, turned, rotation, grey.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    }
    for (const cell::DecodedCode& code : cell::decode_barcodes(turned)) {
      if (std::find(found.begin(), found.end(), code.data) == found.end()) found.push_back(code.data);
    }
  }
  return found;
}

bool contains(const std::vector<std::string>& found, const std::string& text) {
  return std::find(found.begin(), found.end(), text) != found.end();
}

TEST(Ean13, CheckDigitAndLayout) {
  EXPECT_EQ(ean13_check_digit("400638133393"), '1');
  EXPECT_EQ(ean13_check_digit("590123412345"), '7');
  const std::vector<bool> modules = encode_ean13("4006381333931");
  ASSERT_EQ(modules.size(), 95u);
  EXPECT_EQ(std::vector<bool>(modules.begin(), modules.begin() + 3), (std::vector<bool>{true, false, true}));
  EXPECT_EQ(std::vector<bool>(modules.begin() + 45, modules.begin() + 50),
            (std::vector<bool>{false, true, false, true, false}));
  EXPECT_THROW(encode_ean13("4006381333932"), std::invalid_argument);
  EXPECT_THROW(encode_ean13("40063813339"), std::invalid_argument);
}

TEST(Ean13, ZBarDecodesTheLabel) {
  // (A leading 0 would be reported as UPC-A by ZBar.)
  for (const std::string twelve : {"400638133393", "590123412345", "871125300120", "978030640615", "123456789012"}) {
    const std::string code = twelve + ean13_check_digit(twelve);
    const cv::Mat label = draw_barcode_label(encode_ean13(code), code, 3, 40);
    EXPECT_TRUE(contains(decode(label), code)) << code;
  }
}

TEST(Code128, ZBarDecodesEveryCharacterAndTheDigitSet) {
  // Every printable ASCII character of set B, in chunks, and digit runs for set C.
  std::vector<std::string> texts = {"BP-2026/12", "123456", "SKU12345", "A1234567B", "00", "1234567"};
  for (int c = 32; c < 127; c += 8) {
    std::string chunk;
    for (int k = c; k < c + 8 && k < 127; ++k) chunk += static_cast<char>(k);
    texts.push_back(chunk);
  }
  for (const std::string& text : texts) {
    const cv::Mat label = draw_barcode_label(encode_code128(text), text, 3, 40);
    EXPECT_TRUE(contains(decode(label), text)) << "'" << text << "'";
  }
  EXPECT_THROW(encode_code128("caf\xc3\xa9"), std::invalid_argument);
}

TEST(RenderedBarcodes, ZBarReadsTheTopLabelInTheCameraImage) {
  int decoded = 0;
  for (Symbology symbology : {Symbology::ean13, Symbology::code128}) {
    for (Surface surface : {Surface::minimal, Surface::high, Surface::none}) {
      Box box = upright_box(1, {0.3, 0.2, 0.12}, {0.03, -0.02}, 0.0, 0.4);
      box.surface = surface;
      box.symbology = symbology;
      box.barcode = symbology == Symbology::ean13 ? "4006381333931" : "BP47088";
      const World world(SimOptions{}, {box});
      ASSERT_FALSE(world.find(1)->barcode.empty());
      const std::vector<std::string> found = decode(world.render().rgb.bgr);
      EXPECT_TRUE(contains(found, box.barcode))
          << box.barcode << " on " << to_string(surface) << ", found " << ::testing::PrintToString(found);
      decoded += contains(found, box.barcode) ? 1 : 0;
    }
  }
  EXPECT_EQ(decoded, 6);
}

TEST(RenderedBarcodes, GeneratedScenesCarryDecodableCodes) {
  SimOptions options;
  options.scene.arrangement = "adjacent";
  options.scene.boxes = 2;
  options.scene.surface = "minimal";
  options.scene.min_box_mm = {200.0, 150.0, 50.0};
  options.scene.seed = 8;
  const World world(options);
  const std::vector<std::string> found = decode(world.render().rgb.bgr);
  for (const Box& box : world.boxes()) {
    ASSERT_FALSE(box.barcode.empty());
    EXPECT_TRUE(contains(found, box.barcode)) << box.barcode;
  }
}

TEST(RenderedBarcodes, TheBarcodeZoneViewShowsTheSideLabel) {
  Box box = upright_box(1, {0.3, 0.2, 0.12}, {0.0, 0.0});
  box.barcode = "5901234123457";
  const World world(SimOptions{}, {box});
  const cv::Mat view = world.render_barcode_view(1);
  ASSERT_FALSE(view.empty());
  EXPECT_EQ(view.type(), CV_8UC1);
  EXPECT_TRUE(contains(decode(view), "5901234123457"));
  Box plain = upright_box(2, {0.3, 0.2, 0.12}, {0.0, 0.0});
  const World unlabelled(SimOptions{}, {plain});
  EXPECT_TRUE(unlabelled.render_barcode_view(2).empty());
}

TEST(RenderedBarcodes, TheBarcodeZoneViewSeesTheWholeFaceOfALongBox) {
  // 400 mm long: wider than the scanner's 40 deg field at 0.3 m (218 mm), where a label near one
  // end would lie outside it. The view widens to the face with a margin: its outer columns show
  // the dark background, its middle the box.
  Box box = upright_box(1, {0.4, 0.1, 0.1}, {0.0, 0.0});
  box.barcode = "5901234123457";
  const World world(SimOptions{}, {box});
  const cv::Mat view = world.render_barcode_view(1);
  ASSERT_FALSE(view.empty());
  EXPECT_GT(view.cols, 1280);
  const double left = cv::mean(view.colRange(0, 5))[0];
  const double right = cv::mean(view.colRange(view.cols - 5, view.cols))[0];
  const double middle = cv::mean(view.colRange(view.cols / 2 - 2, view.cols / 2 + 3))[0];
  EXPECT_LT(std::max(left, right), middle / 2.0) << left << " " << right << " " << middle;
  EXPECT_TRUE(contains(decode(view), "5901234123457"));
}

TEST(RenderedBarcodes, ACodeThatFitsNowhereIsNotInTheTruth) {
  Box tiny = upright_box(1, {0.075, 0.05, 0.02}, {0.0, 0.0});
  tiny.barcode = "4006381333931";
  const World world(noiseless(), {tiny});
  EXPECT_TRUE(world.truth().boxes[0].barcode.empty());
}

}  // namespace
}  // namespace binpick::sim
