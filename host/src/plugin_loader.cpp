// The dlopen plugin loader (see plugin_loader.hpp).
#include "rgbdflow/graph/plugin_loader.hpp"

#include <dlfcn.h>
#include <elf.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <set>
#include <sstream>
#include <stdexcept>

namespace rgbdflow {

namespace fs = std::filesystem;

namespace {
constexpr const char* kNodePrefix = "rgbdflow_node_";
constexpr const char* kExtPrefix = "rgbdflow_ext_";

using AbiFn = int (*)();
using RegisterFn = void (*)(Registry*);

std::vector<std::string> split_path(const char* value) {
  std::vector<std::string> out;
  std::istringstream in(value ? value : "");
  for (std::string part; std::getline(in, part, ':');)
    if (!part.empty()) out.push_back(part);
  return out;
}

// ---------------------------------------------------------------------------
// A plugin file is checked before dlopen maps it: a truncated or foreign file must be
// refused with a reason, never mapped (touching a mapped page past the end of a file
// is SIGBUS). Only pread(), no mmap.

#if defined(__x86_64__)
constexpr int kHostMachine = EM_X86_64;
constexpr const char* kHostMachineName = "x86-64";
#elif defined(__aarch64__)
constexpr int kHostMachine = EM_AARCH64;
constexpr const char* kHostMachineName = "AArch64";
#elif defined(__riscv) && __riscv_xlen == 64
constexpr int kHostMachine = EM_RISCV;
constexpr const char* kHostMachineName = "RISC-V";
#else
constexpr int kHostMachine = -1;  // not checked
constexpr const char* kHostMachineName = "this machine";
#endif

constexpr const char* kRegisterSymbol = "rgbdflow_plugin_register";

class FileReader {
 public:
  explicit FileReader(const std::string& path) : fd_(::open(path.c_str(), O_RDONLY | O_CLOEXEC)) {}
  ~FileReader() {
    if (fd_ >= 0) ::close(fd_);
  }
  FileReader(const FileReader&) = delete;
  FileReader& operator=(const FileReader&) = delete;
  [[nodiscard]] int fd() const { return fd_; }
  /// Reads exactly `n` bytes at `offset`; false past the end of the file or on error.
  bool read(std::uint64_t offset, void* out, std::size_t n) const {
    auto* p = static_cast<char*>(out);
    while (n > 0) {
      const ssize_t got = ::pread(fd_, p, n, static_cast<off_t>(offset));
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) return false;
      p += got;
      n -= static_cast<std::size_t>(got);
      offset += static_cast<std::uint64_t>(got);
    }
    return true;
  }

 private:
  int fd_;
};

/// Whether [offset, offset + size) lies inside a file of `file_size` bytes (no overflow).
bool inside(std::uint64_t offset, std::uint64_t size, std::uint64_t file_size) {
  return offset <= file_size && size <= file_size - offset;
}

/// Why `path` cannot be an rgbdflow plugin for this process, or "" when it may be loaded.
std::string plugin_file_problem(const std::string& path) {
  FileReader f(path);
  if (f.fd() < 0) return std::string("cannot open it: ") + std::strerror(errno);
  struct stat st {};
  if (::fstat(f.fd(), &st) != 0) return std::string("cannot stat it: ") + std::strerror(errno);
  if (!S_ISREG(st.st_mode)) return "not a regular file";
  const auto size = static_cast<std::uint64_t>(st.st_size);
  const std::string bytes = " (the file has " + std::to_string(size) + " bytes)";
  unsigned char ident[EI_NIDENT] = {};
  if (size < EI_NIDENT || !f.read(0, ident, EI_NIDENT) || std::memcmp(ident, ELFMAG, SELFMAG) != 0)
    return "not an ELF shared object" + bytes;
  if (ident[EI_CLASS] != ELFCLASS64 || sizeof(void*) != 8)
    return std::string("built for ") + (ident[EI_CLASS] == ELFCLASS32 ? "32-bit" : "another word size") +
           ", this runtime is 64-bit";
  const unsigned char host_data = std::endian::native == std::endian::little ? ELFDATA2LSB : ELFDATA2MSB;
  if (ident[EI_DATA] != host_data) return "built for another byte order";
  Elf64_Ehdr eh{};
  if (size < sizeof eh || !f.read(0, &eh, sizeof eh)) return "truncated ELF header" + bytes;
  if (eh.e_type != ET_DYN) return "not a shared object (ELF type " + std::to_string(eh.e_type) + ")";
  if (kHostMachine >= 0 && eh.e_machine != kHostMachine)
    return "built for another machine (ELF machine " + std::to_string(eh.e_machine) + "), this runtime is " +
           kHostMachineName;
  // Program headers: every segment dlopen maps must lie inside the file.
  if (eh.e_phentsize != sizeof(Elf64_Phdr) || eh.e_phnum == 0 ||
      !inside(eh.e_phoff, std::uint64_t{eh.e_phnum} * sizeof(Elf64_Phdr), size))
    return "truncated or corrupt: program headers outside the file" + bytes;
  std::vector<Elf64_Phdr> ph(eh.e_phnum);
  if (!f.read(eh.e_phoff, ph.data(), ph.size() * sizeof(Elf64_Phdr)))
    return "cannot read the program headers" + bytes;
  for (const auto& p : ph) {
    if ((p.p_type == PT_LOAD || p.p_type == PT_DYNAMIC) && !inside(p.p_offset, p.p_filesz, size))
      return "truncated: a segment ends at byte " + std::to_string(p.p_offset + p.p_filesz) + bytes;
  }
  // The dynamic symbol table (what dlsym would search) must define the entry point.
  if (eh.e_shnum == 0) return "has no section headers: its rgbdflow entry point cannot be checked";
  if (eh.e_shentsize != sizeof(Elf64_Shdr) ||
      !inside(eh.e_shoff, std::uint64_t{eh.e_shnum} * sizeof(Elf64_Shdr), size))
    return "truncated or corrupt: section headers outside the file" + bytes;
  std::vector<Elf64_Shdr> sh(eh.e_shnum);
  if (!f.read(eh.e_shoff, sh.data(), sh.size() * sizeof(Elf64_Shdr)))
    return "cannot read the section headers" + bytes;
  for (const auto& s : sh) {
    if (s.sh_type != SHT_DYNSYM) continue;
    if (s.sh_entsize != sizeof(Elf64_Sym) || s.sh_link >= sh.size() || !inside(s.sh_offset, s.sh_size, size))
      return "truncated or corrupt: dynamic symbol table outside the file" + bytes;
    const Elf64_Shdr& strtab = sh[s.sh_link];
    if (!inside(strtab.sh_offset, strtab.sh_size, size))
      return "truncated or corrupt: dynamic string table outside the file" + bytes;
    std::vector<Elf64_Sym> syms(s.sh_size / sizeof(Elf64_Sym));
    std::string names(strtab.sh_size, '\0');
    if (!f.read(s.sh_offset, syms.data(), syms.size() * sizeof(Elf64_Sym)) ||
        !f.read(strtab.sh_offset, names.data(), names.size()))
      return "cannot read the dynamic symbol table" + bytes;
    const std::size_t want = std::strlen(kRegisterSymbol);
    for (const auto& sym : syms) {
      if (sym.st_shndx == SHN_UNDEF || sym.st_name >= names.size() || names.size() - sym.st_name <= want)
        continue;
      if (names.compare(sym.st_name, want + 1, kRegisterSymbol, want + 1) == 0) return {};
    }
    break;
  }
  return "has no rgbdflow entry point (rgbdflow_plugin_abi_version / rgbdflow_plugin_register): "
         "was it built with RGBDFLOW_NODE?";
}

/// Directory of the shared object this code lives in (librgbdflow_host.so).
std::string own_library_dir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<const void*>(&split_path), &info) != 0 && info.dli_fname != nullptr) {
    return fs::path(info.dli_fname)
        .parent_path()
        .lexically_normal()
        .string();  // prefix/bin/../lib -> prefix/lib
  }
  return {};
}
}  // namespace

PluginLoader::PluginLoader() : PluginLoader(default_search_path()) {}
PluginLoader::PluginLoader(std::vector<std::string> search_path) : search_path_(std::move(search_path)) {}

std::vector<std::string> PluginLoader::default_search_path() {
  std::vector<std::string> path = split_path(std::getenv("RGBDFLOW_PLUGIN_PATH"));
  // lib/rgbdflow next to this library (librgbdflow_host.so), in the tree it is in (the
  // build tree, or the prefix it was installed to, wherever that is). Nothing else:
  // an installed binary never picks up plugins of the tree it was built in.
  const std::string lib_dir = own_library_dir();  // "" only if dladdr cannot tell
  path.push_back(lib_dir.empty() ? RGBDFLOW_INSTALL_PLUGIN_DIR : (fs::path(lib_dir) / "rgbdflow").string());
  std::vector<std::string> unique;
  std::set<std::string> seen;
  for (auto& p : path) {
    std::error_code ec;
    const std::string key = fs::weakly_canonical(p, ec).string();
    if (seen.insert(ec ? p : key).second) unique.push_back(p);
  }
  return unique;
}

bool PluginLoader::usable_dir(const std::string& dir) const {
  if (auto it = dir_ok_.find(dir); it != dir_ok_.end()) return it->second;
  std::string why;
  bool ok = false;
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) {
    if (errno != ENOENT) why = std::strerror(errno);  // a missing entry is normal (install prefix)
  } else if (!S_ISDIR(st.st_mode)) {
    why = "not a directory";
  } else if (::access(dir.c_str(), R_OK | X_OK) != 0) {
    why = std::strerror(errno);
  } else {
    ok = true;
  }
  if (!why.empty()) {
    const std::string msg = "plugin search path entry " + dir + " is skipped: " + why;
    if (warn_) {
      warn_(msg);
    } else {
      std::fprintf(stderr, "warning: %s\n", msg.c_str());
    }
  }
  dir_ok_[dir] = ok;
  return ok;
}

std::string PluginLoader::find_file(const std::string& file_name) const {
  for (const auto& dir : search_path_) {
    if (!usable_dir(dir)) continue;
    const fs::path candidate = fs::path(dir) / file_name;
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec)) return candidate.string();
  }
  return {};
}

void PluginLoader::load_file(const std::string& path, Registry& registry) {
  const std::string canonical = fs::weakly_canonical(path).string();
  if (std::find(loaded_.begin(), loaded_.end(), canonical) != loaded_.end()) return;
  if (const std::string why = plugin_file_problem(path); !why.empty())
    throw PluginError("refusing plugin " + path + ": " + why);
  // RTLD_LOCAL: plugins do not see each other's symbols; the node SDK library is
  // shared by all of them through the normal dependency.
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* err = dlerror();
    throw PluginError("cannot load plugin " + path + ": " + (err ? err : "unknown dlopen error"));
  }
  auto abi = reinterpret_cast<AbiFn>(dlsym(handle, "rgbdflow_plugin_abi_version"));
  auto reg = reinterpret_cast<RegisterFn>(dlsym(handle, "rgbdflow_plugin_register"));
  if (abi == nullptr || reg == nullptr) {
    dlclose(handle);
    throw PluginError("plugin " + path +
                      " has no rgbdflow entry point (rgbdflow_plugin_abi_version / "
                      "rgbdflow_plugin_register): was it built with RGBDFLOW_NODE?");
  }
  const int version = abi();
  if (version != kAbiVersion) {
    dlclose(handle);
    throw PluginError("plugin " + path + " was built for rgbdflow ABI version " + std::to_string(version) +
                      ", this runtime has ABI version " + std::to_string(kAbiVersion) +
                      ": rebuild the plugin");
  }
  registry.set_current_plugin(path);
  try {
    reg(&registry);
  } catch (...) {
    registry.set_current_plugin({});
    throw;
  }
  registry.set_current_plugin({});
  loaded_.push_back(canonical);
  // Handles stay open for the life of the process: node code must outlive every
  // object it created, and unloading buys nothing here.
}

namespace {
/// "registered node types a, b" / "registered nothing": what a plugin added.
std::string what_was_added(const std::vector<std::string>& before, const std::vector<std::string>& after,
                           const char* kind) {
  std::vector<std::string> added;
  std::set_difference(after.begin(), after.end(), before.begin(), before.end(), std::back_inserter(added));
  if (added.empty()) return "registered nothing";
  std::string out = std::string("registered ") + kind + " ";
  for (std::size_t i = 0; i < added.size(); ++i) out += (i ? ", '" : "'") + added[i] + "'";
  return out;
}
}  // namespace

bool PluginLoader::load_node_type(std::string_view type, Registry& registry) {
  if (registry.find(type) != nullptr) return true;
  const std::string path = find_file(std::string(kNodePrefix) + std::string(type) + ".so");
  if (path.empty()) return false;
  const std::vector<std::string> before = registry.names();
  load_file(path, registry);
  if (registry.find(type) == nullptr)
    throw PluginError("plugin " + path + " loaded but does not provide node type '" + std::string(type) +
                      "': it " + what_was_added(before, registry.names(), "node types") +
                      " (a node plugin registers the type its file name says: RGBDFLOW_NODE(Class, \"" +
                      std::string(type) + "\"))");
  return true;
}

bool PluginLoader::load_extension(std::string_view name, Registry& registry) {
  if (registry.find_extension(name) != nullptr) return true;
  const std::string path = find_file(std::string(kExtPrefix) + std::string(name) + ".so");
  if (path.empty()) return false;
  const std::vector<std::string> before = registry.extension_names();
  load_file(path, registry);
  if (registry.find_extension(name) == nullptr)
    throw PluginError("plugin " + path + " loaded but does not provide extension '" + std::string(name) +
                      "': it " + what_was_added(before, registry.extension_names(), "extensions") +
                      " (RGBDFLOW_EXTENSION(Class, \"" + std::string(name) + "\"))");
  return true;
}

std::vector<std::string> PluginLoader::plugin_files() const {
  std::vector<std::string> files;
  for (const auto& dir : search_path_) {
    if (!usable_dir(dir)) continue;
    std::vector<std::string> here;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec))
      if (entry.path().extension() == ".so") here.push_back(entry.path().string());
    std::sort(here.begin(), here.end());
    files.insert(files.end(), here.begin(), here.end());
  }
  return files;
}

std::vector<std::string> PluginLoader::load_all(Registry& registry, bool extensions_only) {
  std::vector<std::string> errors;
  for (const auto& file : plugin_files()) {
    const std::string stem = fs::path(file).stem().string();
    const bool node = stem.rfind(kNodePrefix, 0) == 0;
    if (node ? extensions_only || registry.find(stem.substr(std::strlen(kNodePrefix)))
             : stem.rfind(kExtPrefix, 0) != 0)
      continue;
    try {
      load_file(file, registry);
    } catch (const std::exception& e) {
      errors.emplace_back(e.what());
    }
  }
  return errors;
}

std::vector<std::string> PluginLoader::available_node_types() const {
  std::set<std::string> names;
  for (const auto& file : plugin_files())
    if (const std::string stem = fs::path(file).stem().string(); stem.rfind(kNodePrefix, 0) == 0)
      names.insert(stem.substr(std::strlen(kNodePrefix)));
  return {names.begin(), names.end()};
}

}  // namespace rgbdflow
