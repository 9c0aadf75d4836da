#pragma once
// Barcode encoders for the printed labels: EAN-13 and Code 128 (sets B and
// C). They produce the module pattern (true = bar) with the quiet zones left
// to the caller, and draw a label the way a label printer would.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace binpick::sim {

/// The check digit of 12 EAN digits; throws std::invalid_argument on other input.
char ean13_check_digit(const std::string& twelve_digits);

/// 95 modules of an EAN-13 code (13 digits with a valid check digit); throws std::invalid_argument otherwise.
std::vector<bool> encode_ean13(const std::string& digits);

/// Modules of a Code 128 symbol: code set C for an even run of digits, set B
/// otherwise (printable ASCII 32..126); throws std::invalid_argument on other characters.
std::vector<bool> encode_code128(const std::string& text);

/// The size in pixels of the label draw_barcode_label() draws for `module_count` modules.
cv::Size barcode_label_size(std::size_t module_count, int pixels_per_module, double bar_height_modules);

/// A white label with the bars, the quiet zones and the human-readable text,
/// `pixels_per_module` pixels per module; 8-bit grey.
cv::Mat draw_barcode_label(const std::vector<bool>& modules, const std::string& text, int pixels_per_module,
                           double bar_height_modules);

}  // namespace binpick::sim
