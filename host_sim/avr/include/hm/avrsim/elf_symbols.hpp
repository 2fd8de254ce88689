// Symbol table of a 32-bit ELF file (the AVR firmware image): names to values, read with the
// system's <elf.h> definitions (no libelf needed). The harness uses it to find the firmware's
// painted stack region (_end .. __stack) and its stack-painting entry point.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace hm::avrsim {

/// Every named symbol of an ELF32 file (little-endian), name -> st_value. Data addresses of AVR
/// images carry the 0x800000 data-space offset.
class ElfSymbols {
 public:
  /// Reads @p path. Throws std::runtime_error naming the file when it cannot be read, is not a
  /// little-endian ELF32 file or has no symbol table.
  explicit ElfSymbols(const std::string& path);
  /// Value of @p name, or nullopt when the image has no such symbol.
  std::optional<uint32_t> find(const std::string& name) const;
  /// Value of @p name. Throws std::runtime_error("<file>: no symbol <name>") when absent.
  uint32_t at(const std::string& name) const;
  /// Number of symbols read.
  size_t size() const { return symbols_.size(); }

 private:
  std::string path_;
  std::map<std::string, uint32_t> symbols_;
};

}  // namespace hm::avrsim
