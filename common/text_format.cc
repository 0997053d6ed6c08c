#include "brakelab/common/text_format.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace brakelab {

std::string FormatDouble(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), x);
  return std::string(buf, res.ptr);
}

std::string FormatFixed(double x, int decimals) {
  if (!std::isfinite(x)) return "nan";
  char buf[400];  // |x| < 1.8e308: 309 digits, the sign, the point and the decimals
  const auto res = std::to_chars(buf, buf + sizeof(buf), x, std::chars_format::fixed,
                                 std::clamp(decimals, 0, 17));
  return std::string(buf, res.ptr);
}

std::string JsonNumber(double x) { return std::isfinite(x) ? FormatDouble(x) : "null"; }

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

void JsonObject::Key(std::string_view key) {
  if (!body_.empty()) body_ += ", ";
  body_ += JsonString(std::string(key)) + ": ";
}

void JsonObject::Number(std::string_view key, double value) {
  Key(key);
  body_ += JsonNumber(value);
}

void JsonObject::Raw(std::string_view key, const std::string& json) {
  Key(key);
  body_ += json;
}

void JsonObject::String(std::string_view key, const std::string& value) {
  Key(key);
  body_ += JsonString(value);
}

}  // namespace brakelab
