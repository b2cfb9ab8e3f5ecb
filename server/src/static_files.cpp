#include "cfdtiles/server/static_files.hpp"

#include <fcntl.h>
#include <sys/stat.h>

#include <array>
#include <climits>
#include <cstdlib>
#include <utility>

#include "cfdtiles/server/http_util.hpp"

namespace cfdtiles::server {

std::string_view mime_type(std::string_view filename) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 22> kTypes = {{
      {".html", "text/html; charset=utf-8"},
      {".htm", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".map", "application/json"},
      {".wasm", "application/wasm"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".jpg", "image/jpeg"},
      {".jpeg", "image/jpeg"},
      {".gif", "image/gif"},
      {".webp", "image/webp"},
      {".ico", "image/x-icon"},
      {".txt", "text/plain; charset=utf-8"},
      {".md", "text/markdown; charset=utf-8"},
      {".glb", "model/gltf-binary"},
      {".gltf", "model/gltf+json"},
      {".woff2", "font/woff2"},
      {".woff", "font/woff"},
      {".glsl", "text/plain; charset=utf-8"},
  }};
  const size_t dot = filename.rfind('.');
  if (dot != std::string_view::npos) {
    std::string ext(filename.substr(dot));
    for (char& c : ext) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    for (const auto& [e, type] : kTypes)
      if (e == ext) return type;
  }
  return "application/octet-stream";
}

std::optional<StaticFiles> StaticFiles::open(const std::filesystem::path& root, std::string& error) {
  char buf[PATH_MAX];
  if (!::realpath(root.c_str(), buf)) {
    error = "--web " + root.string() + ": no such directory";
    return std::nullopt;
  }
  struct stat st {};
  if (::stat(buf, &st) != 0 || !S_ISDIR(st.st_mode)) {
    error = "--web " + root.string() + ": not a directory";
    return std::nullopt;
  }
  StaticFiles s;
  s.root_ = buf;
  if (s.root_ == "/") s.root_.clear();  // so root_ + "/" is the prefix every file must have
  return s;
}

namespace {
// realpath of `path` if it exists and lies under `root` (canonical, no trailing '/').
std::optional<std::string> resolve_under(const std::string& root, const std::string& path) {
  char buf[PATH_MAX];
  if (!::realpath(path.c_str(), buf)) return std::nullopt;
  std::string real = buf;
  if (real.size() <= root.size() || real.compare(0, root.size(), root) != 0 || real[root.size()] != '/')
    return std::nullopt;
  return real;
}
}  // namespace

StaticLookup StaticFiles::find(const std::vector<std::string>& segments) const {
  StaticLookup out;
  std::string path = root_;
  bool trailing_slash = false;
  for (size_t i = 0; i < segments.size(); ++i) {
    const std::string& seg = segments[i];
    if (seg.empty()) {  // only the last one can be empty (split_path)
      trailing_slash = true;
      break;
    }
    if (seg.front() == '.') return out;  // .git, .env, ...: never served
    path += '/';
    path += seg;
  }
  auto real = resolve_under(root_, trailing_slash ? path + "/index.html" : path);
  if (!real) return out;
  struct stat st {};
  if (::stat(real->c_str(), &st) != 0) return out;
  if (S_ISDIR(st.st_mode)) {
    if (trailing_slash) return out;
    out.kind = StaticLookup::redirect;  // "/docs" → "/docs/"
    return out;
  }
  // The canonical path has no symlinks left: O_NOFOLLOW refuses one swapped in since.
  const int fd = ::open(real->c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return out;
  auto handle = std::make_shared<const FileHandle>(fd);
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) return out;
  out.kind = StaticLookup::found;
  out.file.file = std::move(handle);
  out.file.size = static_cast<uint64_t>(st.st_size);
  out.file.mtime = st.st_mtim.tv_sec;
  const uint64_t mtime_ns = static_cast<uint64_t>(st.st_mtim.tv_sec) * 1000000000ull + st.st_mtim.tv_nsec;
  out.file.etag = etag_pair(mtime_ns, out.file.size);
  out.file.mime = mime_type(*real);
  return out;
}

}  // namespace cfdtiles::server
