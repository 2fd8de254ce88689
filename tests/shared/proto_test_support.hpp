// Test-side references for the wire protocol, written independently of shared/src: a bit-by-bit
// CRC, the COBS encoder from Cheshire & Baker's paper, and a parser of kSchemaText that generates
// random wire payloads (with the value of every field by name) for the table-driven codec tests.
#pragma once
#include <cctype>
#include <cstdint>
#include <functional>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace hm_test {

using Bytes = std::vector<uint8_t>;

// CRC-16/CCITT-FALSE, one bit at a time, straight from the definition.
inline uint16_t crc16_bitwise(const uint8_t* data, size_t len) {
  uint16_t crc = 0xFFFF;
  for (size_t i = 0; i < len; ++i) {
    crc = static_cast<uint16_t>(crc ^ (data[i] << 8));
    for (int b = 0; b < 8; ++b) {
      crc = (crc & 0x8000) ? static_cast<uint16_t>((crc << 1) ^ 0x1021)
                           : static_cast<uint16_t>(crc << 1);
    }
  }
  return crc;
}

// COBS encoder as in the paper (handles 254-byte runs; like the paper's and Wikipedia's code, a
// full 0xFF block at the very end is not followed by an empty block), no delimiter.
inline Bytes cobs_encode_reference(const Bytes& in) {
  Bytes out(1, 0);
  size_t code_pos = 0;
  uint8_t code = 1;
  for (size_t i = 0; i < in.size(); ++i) {
    if (in[i] == 0) {
      out[code_pos] = code;
      code_pos = out.size();
      out.push_back(0);
      code = 1;
      continue;
    }
    out.push_back(in[i]);
    if (++code == 0xFF) {
      out[code_pos] = code;
      code = 1;
      if (i + 1 == in.size()) return out;
      code_pos = out.size();
      out.push_back(0);
    }
  }
  out[code_pos] = code;
  return out;
}

// ---------------------------------------------------------------- schema text

struct Field {
  std::string name;
  std::string type;        // u8 u16 u32 i16 i32 u4, or "" for a struct element
  size_t array_n = 0;      // 0 = scalar
  std::vector<Field> sub;  // element fields of a struct array
};

struct MsgSchema {
  std::string name;
  int type = 0;
  std::vector<Field> fields;
};

class SchemaParser {
 public:
  explicit SchemaParser(const std::string& text) : s_(text) {}

  std::vector<MsgSchema> parse() {
    std::vector<MsgSchema> out;
    while (pos_ < s_.size()) {
      MsgSchema m;
      m.name = ident();
      expect('=');
      m.type = std::stoi(until('{'), nullptr, 16);
      expect('{');
      m.fields = fields();
      expect('}');
      expect(';');
      out.push_back(m);
    }
    return out;
  }

 private:
  std::vector<Field> fields() {
    std::vector<Field> f;
    for (;;) {
      Field x;
      x.name = ident();
      expect(':');
      if (peek() == '{') {
        expect('{');
        x.sub = fields();
        expect('}');
      } else {
        x.type = ident();
      }
      if (peek() == '[') {
        expect('[');
        x.array_n = std::stoul(until(']'));
        expect(']');
      }
      f.push_back(x);
      if (peek() != ',') break;
      expect(',');
    }
    return f;
  }
  char peek() const { return pos_ < s_.size() ? s_[pos_] : '\0'; }
  void expect(char c) {
    if (peek() != c)
      throw std::runtime_error(std::string("schema: expected ") + c + " at " +
                               std::to_string(pos_));
    ++pos_;
  }
  std::string ident() {
    size_t b = pos_;
    while (pos_ < s_.size() && (isalnum(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '_'))
      ++pos_;
    if (b == pos_)
      throw std::runtime_error("schema: identifier expected at " + std::to_string(pos_));
    return s_.substr(b, pos_ - b);
  }
  std::string until(char c) {
    size_t e = s_.find(c, pos_);
    if (e == std::string::npos) throw std::runtime_error("schema: unterminated");
    std::string r = s_.substr(pos_, e - pos_);
    pos_ = e;
    return r;
  }
  std::string s_;
  size_t pos_ = 0;
};

inline size_t scalar_bytes(const std::string& t) {
  if (t == "u8") return 1;
  if (t == "u16" || t == "i16") return 2;
  if (t == "u32" || t == "i32") return 4;
  throw std::runtime_error("schema: unknown type " + t);
}

// Largest payload of a message per the schema (arrays full).
inline size_t schema_max_bytes(const std::vector<Field>& fields) {
  size_t n = 0;
  for (const Field& f : fields) {
    if (f.type == "u4") {
      n += (f.array_n + 1) / 2;
    } else if (!f.sub.empty()) {
      n += f.array_n * schema_max_bytes(f.sub);
    } else {
      n += scalar_bytes(f.type) * (f.array_n ? f.array_n : 1);
    }
  }
  return n;
}

// A generated payload and the value of each field: "x_mm", "readings[3].range_mm",
// "cells_packed[7]" (one 4-bit cell), etc.
struct Generated {
  Bytes bytes;
  std::map<std::string, int64_t> v;
};

// Random valid payload for @p m. The element count of an array is the preceding `count` or
// `length_cells` field; @p full forces arrays to capacity. Domain rules the decoders enforce:
// `mode` 0..5, `axis` 0..1, `length_cells` >= 1.
inline Generated generate(const MsgSchema& m, std::mt19937& rng, bool full) {
  Generated g;
  int64_t last_count = -1;
  auto put = [&](const std::string& key, const std::string& type, int64_t forced, bool use_forced) {
    size_t n = scalar_bytes(type);
    uint64_t raw = use_forced ? static_cast<uint64_t>(forced)
                              : (static_cast<uint64_t>(rng()) | (uint64_t(rng()) << 32));
    raw &= (n == 4 ? 0xFFFFFFFFull : (1ull << (8 * n)) - 1);
    for (size_t i = 0; i < n; ++i) g.bytes.push_back(static_cast<uint8_t>(raw >> (8 * i)));
    int64_t val = static_cast<int64_t>(raw);
    if (type[0] == 'i' && (raw >> (8 * n - 1)) != 0) val -= int64_t(1) << (8 * n);
    g.v[key] = val;
    return val;
  };
  std::function<void(const std::vector<Field>&, const std::string&)> walk;
  walk = [&](const std::vector<Field>& fields, const std::string& prefix) {
    for (const Field& f : fields) {
      const std::string key = prefix + f.name;
      if (f.array_n == 0) {
        if (f.name == "count") {
          int64_t cap = -1;
          // capacity = the array that follows
          for (size_t i = 0; i + 1 < fields.size(); ++i)
            if (fields[i].name == f.name) cap = static_cast<int64_t>(fields[i + 1].array_n);
          last_count = put(key, f.type,
                           full ? cap : std::uniform_int_distribution<int64_t>(0, cap)(rng), true);
        } else if (f.name == "length_cells") {
          int64_t cap = -1;
          for (size_t i = 0; i + 1 < fields.size(); ++i)
            if (fields[i].name == f.name) cap = static_cast<int64_t>(fields[i + 1].array_n);
          last_count = put(key, f.type,
                           full ? cap : std::uniform_int_distribution<int64_t>(1, cap)(rng), true);
        } else if (f.name == "mode") {
          put(key, f.type, std::uniform_int_distribution<int64_t>(0, 5)(rng), true);
        } else if (f.name == "axis") {
          put(key, f.type, std::uniform_int_distribution<int64_t>(0, 1)(rng), true);
        } else {
          put(key, f.type, 0, false);
        }
        continue;
      }
      const size_t n = last_count >= 0 ? static_cast<size_t>(last_count) : f.array_n;
      if (f.type == "u4") {
        std::vector<int> cells(n);
        for (auto& c : cells) c = static_cast<int>(rng() & 0xF);
        for (size_t i = 0; i < n; i += 2) {
          int lo = cells[i], hi = i + 1 < n ? cells[i + 1] : 0;
          g.bytes.push_back(static_cast<uint8_t>(lo | (hi << 4)));
        }
        for (size_t i = 0; i < n; ++i) g.v[key + "[" + std::to_string(i) + "]"] = cells[i];
      } else if (!f.sub.empty()) {
        for (size_t i = 0; i < n; ++i) walk(f.sub, key + "[" + std::to_string(i) + "].");
      } else {
        for (size_t i = 0; i < n; ++i) put(key + "[" + std::to_string(i) + "]", f.type, 0, false);
      }
      last_count = -1;
    }
  };
  walk(m.fields, "");
  return g;
}

}  // namespace hm_test
