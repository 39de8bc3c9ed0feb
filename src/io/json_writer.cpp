#include "sparse_nav/io/json_writer.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "sparse_nav/io/atomic_file.hpp"
#include "sparse_nav/io/number_format.hpp"

namespace sparse_nav::io {

Json& Json::operator[](const std::string& key) {
  if (type_ == Type::kNull) type_ = Type::kObject;
  if (type_ != Type::kObject) throw std::logic_error("Json: operator[] on a non-object");
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    if (keys_[i] == key) return items_[i];
  }
  keys_.push_back(key);
  items_.emplace_back();
  return items_.back();
}

Json& Json::push_back(Json value) {
  if (type_ == Type::kNull) type_ = Type::kArray;
  if (type_ != Type::kArray) throw std::logic_error("Json: push_back on a non-array");
  items_.push_back(std::move(value));
  return items_.back();
}

std::string jsonQuote(const std::string& s) {
  std::string out;
  out.reserve(s.size() + 2);
  out += '"';
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char buffer[8];
          std::snprintf(buffer, sizeof(buffer), "\\u%04x", c);
          out += buffer;
        } else {
          out += ch;
        }
    }
  }
  out += '"';
  return out;
}

void Json::dumpTo(std::string& out, int indent, int depth) const {
  auto newline = [&](int level) {
    if (indent <= 0) return;
    out += '\n';
    out.append(static_cast<std::size_t>(indent) * level, ' ');
  };
  switch (type_) {
    case Type::kNull:
      out += "null";
      return;
    case Type::kBool:
      out += bool_ ? "true" : "false";
      return;
    case Type::kInt:
      out += std::to_string(int_);
      return;
    case Type::kUint:
      out += std::to_string(uint_);
      return;
    case Type::kDouble:
      out += std::isfinite(double_) ? formatDouble(double_) : "null";
      return;
    case Type::kString:
      out += jsonQuote(string_);
      return;
    case Type::kArray:
    case Type::kObject: {
      const bool is_object = type_ == Type::kObject;
      out += is_object ? '{' : '[';
      if (items_.empty()) {
        out += is_object ? '}' : ']';
        return;
      }
      for (std::size_t i = 0; i < items_.size(); ++i) {
        if (i > 0) out += ',';
        newline(depth + 1);
        if (is_object) {
          out += jsonQuote(keys_[i]);
          out += indent > 0 ? ": " : ":";
        }
        items_[i].dumpTo(out, indent, depth + 1);
      }
      newline(depth);
      out += is_object ? '}' : ']';
      return;
    }
  }
}

std::string Json::dump(int indent) const {
  std::string out;
  dumpTo(out, indent, 0);
  return out;
}

void writeJson(const std::string& path, const Json& json) {
  writeFileAtomically(path, json.dump() + "\n");
}

}  // namespace sparse_nav::io
