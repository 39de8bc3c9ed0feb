#pragma once
// A tiny JSON value for the tools' result files (stats.json, plan.json): build a tree, dump it
// pretty-printed. Not a parser; object keys keep insertion order so files read like the code.
//
//   Json stats = Json::object();
//   stats["scans"] = 910;
//   stats["per_scan_ms"]["median"] = 0.2;
//   writeJson(dir + "/stats.json", stats);

#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace sparse_nav::io {

class Json {
 public:
  enum class Type { kNull, kBool, kInt, kUint, kDouble, kString, kArray, kObject };

  Json() = default;  ///< null
  Json(std::nullptr_t) {}
  Json(bool b) : type_(Type::kBool), bool_(b) {}
  Json(double d) : type_(Type::kDouble), double_(d) {}
  Json(float f) : Json(static_cast<double>(f)) {}
  Json(const char* s) : type_(Type::kString), string_(s) {}
  Json(std::string s) : type_(Type::kString), string_(std::move(s)) {}
  /// Any integer type except bool, kept exact (no detour through double).
  template <typename T,
            std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>, int> = 0>
  Json(T v) {
    if constexpr (std::is_signed_v<T>) {
      type_ = Type::kInt;
      int_ = v;
    } else {
      type_ = Type::kUint;
      uint_ = v;
    }
  }

  static Json object() { return Json(Type::kObject); }
  static Json array() { return Json(Type::kArray); }

  Type type() const { return type_; }

  /// Object member, appended (as null) if missing. A null value becomes an empty object first,
  /// so nested objects need no setup. Throws std::logic_error on other types.
  Json& operator[](const std::string& key);
  /// Appends to an array (a null value becomes an empty array first). Returns the new element.
  Json& push_back(Json value);
  /// Members of an object or elements of an array; 0 otherwise.
  std::size_t size() const { return items_.size(); }

  /// Pretty-printed with `indent` spaces per level (0: one line, no spaces), no trailing
  /// newline. Doubles use the shortest round-trip form; NaN and infinities become null (JSON
  /// has no spelling for them). Strings are escaped per RFC 8259; bytes >= 0x80 pass through,
  /// so UTF-8 stays UTF-8.
  std::string dump(int indent = 2) const;

 private:
  explicit Json(Type t) : type_(t) {}
  void dumpTo(std::string& out, int indent, int depth) const;

  Type type_ = Type::kNull;
  bool bool_ = false;
  std::int64_t int_ = 0;
  std::uint64_t uint_ = 0;
  double double_ = 0.0;
  std::string string_;
  std::vector<std::string> keys_;  ///< objects: keys_[i] names items_[i]
  std::vector<Json> items_;
};

/// Escaped JSON string literal of `s`, quotes included.
std::string jsonQuote(const std::string& s);

/// json.dump() + "\n", written atomically (io/atomic_file.hpp); throws core::InputError.
void writeJson(const std::string& path, const Json& json);

}  // namespace sparse_nav::io
