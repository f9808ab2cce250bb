#include "scene/cad_cache.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "scene/build_id.h"
#include "scene/content_hash.h"
#include "scene/input_error.h"
#include "scene/output_file.h"

#ifdef RBSIM_WITH_OCCT
#include <Standard_Version.hxx>
#endif

namespace rbsim {

namespace fs = std::filesystem;

namespace {

// Bump when the entry's layout or load_brep's output changes without a new build id
// (the build id covers every other change once it is the CMake one: see cad_cache_build_id).
constexpr int kCacheSchema = 2;  // 2: trims mapped without NurbsConvert
constexpr char kMagic[8] = {'R', 'B', 'S', 'I', 'M', 'C', 'A', 'D'};
constexpr const char* kEntrySuffix = ".rbcad";
constexpr const char* kNoCacheEnv = "RBSIM_NO_CACHE";

// One warning per process for a cache that cannot be used (sweep points warn each once).
void warn_once(const std::string& problem) {
  static bool warned = false;
  if (warned) return;
  warned = true;
  std::fprintf(stderr, "rbsim: warning: %s; reading CAD files without the cache\n",
               printable(problem).c_str());
}

class Writer {
 public:
  void u8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void i32(std::int32_t v) { raw(&v, sizeof v); }
  void u64(std::uint64_t v) { raw(&v, sizeof v); }
  void f64(double v) { raw(&v, sizeof v); }
  void str(std::string_view s) {
    u64(s.size());
    out_.append(s.data(), s.size());
  }
  template <typename T>
  void doubles(const T* data, std::size_t count, std::size_t per) {
    u64(count);
    raw(data, count * per * sizeof(double));
  }
  void raw(const void* p, std::size_t n) { out_.append(static_cast<const char*>(p), n); }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

// Bounds-checked reads: any overrun marks the reader failed (and returns zeros).
class Reader {
 public:
  explicit Reader(std::string_view bytes) : in_(bytes) {}
  bool ok() const { return ok_; }
  bool at_end() const { return pos_ == in_.size(); }
  std::uint8_t u8() {
    std::uint8_t v = 0;
    raw(&v, 1);
    return v;
  }
  std::int32_t i32() {
    std::int32_t v = 0;
    raw(&v, sizeof v);
    return v;
  }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    raw(&v, sizeof v);
    return v;
  }
  double f64() {
    double v = 0;
    raw(&v, sizeof v);
    return v;
  }
  std::string str() {
    const std::uint64_t n = u64();
    if (!fits(n)) return {};
    std::string s(in_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  // A count of items of `bytes_each` that must fit in what is left.
  std::uint64_t count(std::size_t bytes_each) {
    const std::uint64_t n = u64();
    if (bytes_each > 0 && n > (in_.size() - pos_) / bytes_each) ok_ = false;
    return ok_ ? n : 0;
  }
  template <typename T>
  void doubles(std::vector<T>& out, std::size_t per) {
    const std::uint64_t n = count(per * sizeof(double));
    out.resize(n);
    raw(out.data(), n * per * sizeof(double));
  }
  void raw(void* p, std::size_t n) {
    if (n == 0 || !fits(n)) return;  // an empty vector's data() may be null
    std::memcpy(p, in_.data() + pos_, n);
    pos_ += n;
  }

 private:
  bool fits(std::uint64_t n) {
    if (!ok_ || n > in_.size() - pos_) ok_ = false;
    return ok_;
  }
  std::string_view in_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

std::string stem_of(const std::string& path) { return fs::path(path).stem().string(); }

// The checked body of an entry: magic, payload length, payload, checksum. Returns the
// payload, or an empty view when the bytes are not a whole entry.
bool entry_payload(std::string_view bytes, std::string_view& payload) {
  constexpr std::size_t head = sizeof kMagic + 8, tail = 8;
  if (bytes.size() < head + tail || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    return false;
  }
  std::uint64_t length = 0, checksum = 0;
  std::memcpy(&length, bytes.data() + sizeof kMagic, 8);
  if (length != bytes.size() - head - tail) return false;
  std::memcpy(&checksum, bytes.data() + head + length, 8);
  if (scene::fnv1a64(bytes.substr(0, head + length)) != checksum) return false;
  payload = bytes.substr(head, length);
  return true;
}

bool read_file(const fs::path& path, std::string& bytes) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (ec || !in) return false;
  bytes.resize(size);
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  return static_cast<std::uintmax_t>(in.gcount()) == size;  // a shorter file: not whole
}

// The folder, made when missing; empty (after one warning) when it cannot be made.
std::string usable_dir() {
  const std::string dir = cad_cache_dir();
  if (dir.empty()) {
    warn_once("no CAD cache folder (neither XDG_CACHE_HOME nor HOME is set)");
    return {};
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir, ec)) {
    warn_once(fmt::format("CAD cache {}: cannot make the folder ({})", dir,
                          ec ? ec.message() : "not a folder"));
    return {};
  }
  return dir;
}

void store(const std::string& entry, const std::string& bytes) {
  try {
    AtomicOutputFile out(entry);
    out.write(bytes);
    out.commit();
  } catch (const std::exception& e) {
    warn_once(fmt::format("CAD cache: cannot write {}", e.what()));
  }
}

}  // namespace

void disable_cad_cache() { ::setenv(kNoCacheEnv, "1", 1); }

bool cad_cache_enabled() {
  const char* v = std::getenv(kNoCacheEnv);
  return v == nullptr || v[0] == '\0' || std::strcmp(v, "0") == 0;
}

std::string cad_cache_dir() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg != nullptr && xdg[0] == '/') return (fs::path(xdg) / "rbsim").string();
  const char* home = std::getenv("HOME");
  if (home != nullptr && home[0] != '\0') return (fs::path(home) / ".cache" / "rbsim").string();
  return {};
}

std::string cad_cache_build_id() {
  // The build id (scene/build_id.h: commit, uncommitted changes, build type) with
  // kCacheSchema, the compiler and OpenCASCADE beside it. Built without git (commit
  // "unknown") the executable's own size and modification time stand in, as they change
  // with every relink, so a rebuilt reader never takes an older build's entries.
  static const std::string id = [] {
#ifdef RBSIM_WITH_OCCT
    const char* occt = OCC_VERSION_COMPLETE;
#else
    const char* occt = "none";
#endif
    std::string build = sim_build();
    if (std::string(build_info::kCommit) == "unknown") {
      std::error_code ec;
      const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
      const std::uintmax_t size = ec ? 0 : fs::file_size(exe, ec);
      const auto mtime = ec ? 0 : fs::last_write_time(exe, ec).time_since_epoch().count();
      build += fmt::format(" exe {} {}", size, mtime);
    }
    return fmt::format("schema{}-{}", kCacheSchema,
                       scene::hash_hex(scene::fnv1a64(fmt::format(
                           "{}|occt {}|build {}", __VERSION__, occt, build))));
  }();
  return id;
}

std::string cad_cache_settings(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const bool step = ext == ".stp" || ext == ".step";
  return fmt::format("reader={};trim_tolerance={}", step ? "step" : "iges", kTrimTolerance);
}

std::string cad_cache_key_text(const std::string& content_hash, const std::string& settings,
                               const std::string& build_id) {
  return fmt::format("content={}\n{}\nbuild={}", content_hash, settings, build_id);
}

std::string cad_cache_key(const std::string& key_text) {
  return scene::hash_hex(scene::fnv1a64(key_text));
}

std::string serialize_cad_entry(const BrepModel& m, const std::string& key_text,
                                const std::string& source_path) {
  Writer w;
  w.raw(kMagic, sizeof kMagic);
  w.u64(0);  // payload length, filled in below
  w.str(key_text);
  w.str(source_path);
  // A model without a name takes the file's stem: another path of the same bytes gets its own.
  w.str(m.named_by_stem ? std::string() : m.name);
  w.u8(m.named_by_stem ? 1 : 0);
  w.i32(m.faces);
  w.i32(m.unsupported);
  w.u64(m.surface_types.size());
  for (const auto& [type, n] : m.surface_types) {
    w.str(type);
    w.i32(n);
  }
  // Warnings begin with the CAD file's path: stored without it, given the reader's own.
  const std::string prefix = source_path + ": ";
  w.u64(m.warnings.size());
  for (const std::string& warning : m.warnings) {
    const bool named = warning.compare(0, prefix.size(), prefix) == 0;
    w.u8(named ? 1 : 0);
    w.str(named ? warning.substr(prefix.size()) : warning);
  }
  w.u64(m.patches.size());
  for (const RationalPatch& p : m.patches) {
    w.i32(p.order_u);
    w.i32(p.order_v);
    w.i32(p.count_u);
    w.i32(p.count_v);
    w.doubles(p.knots_u.data(), p.knots_u.size(), 1);
    w.doubles(p.knots_v.data(), p.knots_v.size(), 1);
    w.doubles(p.points.data(), p.points.size(), 4);
    w.doubles(p.factors.data(), p.factors.size(), 1);
  }
  w.u64(m.trims.size());
  for (const Trim& t : m.trims) {
    w.f64(t.tolerance);
    w.u64(t.chains.size());
    for (const auto& chain : t.chains) w.doubles(chain.data(), chain.size(), 2);
  }
  std::string& bytes = w.bytes();
  const std::uint64_t length = bytes.size() - sizeof kMagic - 8;
  std::memcpy(bytes.data() + sizeof kMagic, &length, 8);
  const std::uint64_t checksum = scene::fnv1a64(bytes);
  bytes.append(reinterpret_cast<const char*>(&checksum), 8);
  return std::move(bytes);
}

bool parse_cad_entry(std::string_view bytes, const std::string& key_text,
                     const std::string& source_path, BrepModel& out) {
  std::string_view payload;
  if (!entry_payload(bytes, payload)) return false;
  Reader r(payload);
  if (r.str() != key_text) return false;  // a hash collision or a foreign file
  r.str();                                // the path it was first read from
  BrepModel m;
  m.name = r.str();
  m.named_by_stem = r.u8() != 0;
  if (m.named_by_stem) m.name = stem_of(source_path);
  m.faces = r.i32();
  m.unsupported = r.i32();
  for (std::uint64_t n = r.count(12); n > 0 && r.ok(); --n) {
    std::string type = r.str();
    m.surface_types[type] = r.i32();
  }
  for (std::uint64_t n = r.count(9); n > 0 && r.ok(); --n) {
    const bool named = r.u8() != 0;
    m.warnings.push_back(named ? source_path + ": " + r.str() : r.str());
  }
  m.patches.resize(r.count(16 + 32));
  for (RationalPatch& p : m.patches) {
    p.order_u = r.i32();
    p.order_v = r.i32();
    p.count_u = r.i32();
    p.count_v = r.i32();
    r.doubles(p.knots_u, 1);
    r.doubles(p.knots_v, 1);
    r.doubles(p.points, 4);
    r.doubles(p.factors, 1);
    if (!r.ok()) return false;
    try {
      validate(p);  // knot, count and weight checks: an entry is never trusted
    } catch (const GeometryError&) {
      return false;
    }
  }
  m.trims.resize(r.count(16));
  for (Trim& t : m.trims) {
    t.tolerance = r.f64();
    t.chains.resize(r.count(8));
    for (auto& chain : t.chains) r.doubles(chain, 2);
    t.finish();
  }
  if (!r.ok() || !r.at_end() || m.trims.size() != m.patches.size() || m.patches.empty()) {
    return false;
  }
  out = std::move(m);
  return true;
}

BrepModel load_brep_cached(const std::string& path) {
  if (!cad_cache_enabled()) return load_brep(path);
  const std::string dir = usable_dir();
  if (dir.empty()) return load_brep(path);
  // read_text_file: the file counts as an input on a hit too (no output may replace it,
  // output_file.h), and its size limit holds; the hash is file_content_hash's.
  const std::string key_text =
      cad_cache_key_text(scene::hash_hex(scene::fnv1a64(read_text_file(path))),
                         cad_cache_settings(path), cad_cache_build_id());
  const fs::path entry = fs::path(dir) / (cad_cache_key(key_text) + kEntrySuffix);
  std::string bytes;
  std::error_code ec;
  if (fs::exists(entry, ec) && read_file(entry, bytes)) {
    BrepModel m;
    if (parse_cad_entry(bytes, key_text, path, m)) return m;
    std::fprintf(stderr, "rbsim: warning: CAD cache entry %s is damaged or not this file's: "
                         "rebuilt from %s\n",
                 printable(entry.string()).c_str(), printable(path).c_str());
  }
  BrepModel m = load_brep(path);
  store(entry.string(), serialize_cad_entry(m, key_text, path));
  return m;
}

std::vector<CadCacheEntry> list_cad_cache(const std::string& dir) {
  std::vector<CadCacheEntry> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().extension() != kEntrySuffix || !it->is_regular_file(ec)) continue;
    CadCacheEntry e;
    e.file = it->path().filename().string();
    e.bytes = it->file_size(ec);
    std::string bytes;
    std::string_view payload;
    if (read_file(it->path(), bytes) && entry_payload(bytes, payload)) {
      Reader r(payload);
      r.str();  // key
      e.source = r.str();
      e.model = r.str();
      if (r.u8() != 0) e.model = stem_of(e.source);
      e.whole = r.ok();
    }
    out.push_back(std::move(e));
  }
  std::sort(out.begin(), out.end(),
            [](const CadCacheEntry& a, const CadCacheEntry& b) { return a.file < b.file; });
  return out;
}

int clear_cad_cache(const std::string& dir) {
  std::vector<fs::path> entries, temporaries;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const std::size_t tmp = name.find(std::string(kEntrySuffix) + ".tmp-");
    if (it->path().extension() == kEntrySuffix) entries.push_back(it->path());
    // KEY.rbcad.tmp-PID-XXXXXX: a writer's temporary (removed when its process is gone).
    if (tmp != std::string::npos) {
      temporaries.push_back(it->path().parent_path() / name.substr(0, tmp + std::strlen(kEntrySuffix)));
    }
  }
  int removed = 0;
  for (const fs::path& p : entries) {
    std::error_code rm;
    if (fs::remove(p, rm)) ++removed;
    if (rm) throw fs::filesystem_error("cannot remove", p, rm);
  }
  for (const fs::path& target : temporaries) remove_stale_temporaries(target.string());
  return removed;
}

}  // namespace rbsim
