#pragma once
// A minimal streaming JSON writer (summary.json): keys keep the order they are written in,
// objects and arrays nest, strings are escaped, doubles are written with %.17g (they read back
// exactly) and non-finite doubles as null. Output is indented by two spaces per level.
#include <string>
#include <vector>

namespace ets {

class JsonWriter {
 public:
  /// Inside an object, every value (scalar or nested) is preceded by key(). Misuse asserts.
  JsonWriter& key(const std::string& name);
  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  JsonWriter& value(const std::string& s);
  JsonWriter& value(const char* s);
  JsonWriter& value(double v);  ///< null when not finite
  JsonWriter& value(int v);
  JsonWriter& value(bool v);
  JsonWriter& null();

  /// The document, once every object and array is closed; ends with a newline.
  std::string str() const;

 private:
  struct Level {
    bool object;
    int count;
  };
  void before_value();
  void close(bool object, char bracket);

  std::string out_;
  std::vector<Level> stack_;
  bool after_key_ = false;
};

/// `s` as a JSON string literal, quotes included.
std::string json_string(const std::string& s);

}  // namespace ets
