#pragma once
// A small pretty-printing JSON writer: one key per line, keys in the order
// written, numbers in their shortest exact form, non-finite numbers as null.
#include <string>
#include <vector>

namespace sca::runner {

class JsonWriter {
 public:
  JsonWriter& beginObject(const std::string& key = "");
  JsonWriter& endObject();
  JsonWriter& beginArray(const std::string& key = "");
  JsonWriter& endArray();
  JsonWriter& value(const std::string& key, double v);
  JsonWriter& value(const std::string& key, long v);
  JsonWriter& value(const std::string& key, int v) { return value(key, static_cast<long>(v)); }
  JsonWriter& value(const std::string& key, bool v);
  JsonWriter& value(const std::string& key, const std::string& v);
  JsonWriter& value(const std::string& key, const char* v) { return value(key, std::string(v)); }
  JsonWriter& null(const std::string& key);
  /// The document, ending with a newline. All containers must be closed.
  std::string str() const;

 private:
  void prefix(const std::string& key);
  std::string out_;
  std::vector<bool> first_;   ///< per open container: no element written yet
  std::vector<bool> is_array_;
};

/// `s` as a JSON string literal (with quotes).
std::string jsonQuote(const std::string& s);

}  // namespace sca::runner
