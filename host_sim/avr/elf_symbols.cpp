// ELF32 symbol table reader (see elf_symbols.hpp).
#include "hm/avrsim/elf_symbols.hpp"

#include <elf.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <vector>

namespace hm::avrsim {
namespace {

template <typename T>
T read_at(const std::vector<char>& img, size_t off, const std::string& path) {
  if (off > img.size() || img.size() - off < sizeof(T)) {
    throw std::runtime_error(path + ": truncated ELF file");
  }
  T v;
  std::memcpy(&v, img.data() + off, sizeof(T));
  return v;
}

}  // namespace

ElfSymbols::ElfSymbols(const std::string& path) : path_(path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot open");
  const std::vector<char> img((std::istreambuf_iterator<char>(f)),
                              std::istreambuf_iterator<char>());
  const auto eh = read_at<Elf32_Ehdr>(img, 0, path);
  if (std::memcmp(eh.e_ident, ELFMAG, SELFMAG) != 0 || eh.e_ident[EI_CLASS] != ELFCLASS32 ||
      eh.e_ident[EI_DATA] != ELFDATA2LSB) {
    throw std::runtime_error(path + ": not a little-endian 32-bit ELF file");
  }
  bool found = false;
  for (size_t i = 0; i < eh.e_shnum; ++i) {
    const auto sh = read_at<Elf32_Shdr>(img, eh.e_shoff + i * eh.e_shentsize, path);
    if (sh.sh_type != SHT_SYMTAB || sh.sh_entsize == 0) continue;
    found = true;
    const auto strtab = read_at<Elf32_Shdr>(img, eh.e_shoff + sh.sh_link * eh.e_shentsize, path);
    for (size_t k = 0; k < sh.sh_size / sh.sh_entsize; ++k) {
      const auto sym = read_at<Elf32_Sym>(img, sh.sh_offset + k * sh.sh_entsize, path);
      if (sym.st_name == 0 || sym.st_name >= strtab.sh_size) continue;
      const char* name = img.data() + strtab.sh_offset + sym.st_name;
      const size_t max = static_cast<size_t>(strtab.sh_size - sym.st_name);
      symbols_.emplace(std::string(name, strnlen(name, max)), sym.st_value);
    }
  }
  if (!found) throw std::runtime_error(path + ": no symbol table (stripped image?)");
}

std::optional<uint32_t> ElfSymbols::find(const std::string& name) const {
  const auto it = symbols_.find(name);
  if (it == symbols_.end()) return std::nullopt;
  return it->second;
}

uint32_t ElfSymbols::at(const std::string& name) const {
  const auto v = find(name);
  if (!v) throw std::runtime_error(path_ + ": no symbol " + name);
  return *v;
}

}  // namespace hm::avrsim
