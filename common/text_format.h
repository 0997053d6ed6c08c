// Number and string formatting shared by every output (CSV, JSON, stdout), so a value is written
// the same way everywhere.
#ifndef BRAKELAB_COMMON_TEXT_FORMAT_H_
#define BRAKELAB_COMMON_TEXT_FORMAT_H_

#include <string>
#include <string_view>

namespace brakelab {

// Shortest decimal text that reads back to the same double (std::to_chars); "nan", "inf".
std::string FormatDouble(double x);

// Fixed-point text with `decimals` digits after the point (correctly rounded, std::to_chars);
// "nan" for any non-finite value. For tables a reader compares by eye: "35.69 m".
std::string FormatFixed(double x, int decimals);

// JSON has no NaN or infinity: those become null.
std::string JsonNumber(double x);

// A JSON string literal with the escapes JSON requires.
std::string JsonString(const std::string& s);

// A flat JSON object written field by field, in order: {"a": 1, "b": "x"}.
class JsonObject {
 public:
  void Number(std::string_view key, double value);
  void String(std::string_view key, const std::string& value);
  void Raw(std::string_view key, const std::string& json);  // an already-written JSON value
  std::string str() const { return "{" + body_ + "}"; }

 private:
  void Key(std::string_view key);
  std::string body_;
};

}  // namespace brakelab

#endif  // BRAKELAB_COMMON_TEXT_FORMAT_H_
