// JSON files: reading with line/column and JSON-pointer errors, atomic writing (temporary file,
// fsync, rename).
#include "cellsched/io/files.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>
#include <system_error>
#include <vector>

namespace cellsched::io {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

/// Tries at finding an unused temporary name before giving up.
constexpr int kMaxTempNameTries = 100;

/// Builds the document from nlohmann's SAX events, checking as it goes: a key given twice in one
/// object (nlohmann would keep the last one silently), nesting deeper than kMaxJsonDepth, and the
/// optional limit on the length of one top-level array. (nlohmann's parser with a callback would
/// do the checks too, but it rescans an array after every object in it: quadratic in its length.)
class CheckedDomBuilder {
 public:
  CheckedDomBuilder(json& root, const std::string& source,
                    const std::optional<TopLevelArrayLimit>& limit)
      : root_(root), source_(source), limit_(limit) {}

  bool null() { return add(json(nullptr)); }
  bool boolean(bool v) { return add(json(v)); }
  bool number_integer(json::number_integer_t v) { return add(json(v)); }
  bool number_unsigned(json::number_unsigned_t v) { return add(json(v)); }
  bool number_float(json::number_float_t v, const json::string_t& /*text*/) { return add(json(v)); }
  bool string(json::string_t& v) { return add(json(std::move(v))); }
  bool binary(json::binary_t& v) { return add(json::binary(std::move(v))); }
  bool start_object(std::size_t /*size*/) { return open(json::object()); }
  bool start_array(std::size_t /*size*/) { return open(json::array()); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }

  bool key(json::string_t& k) {
    Frame& f = frames_.back();
    f.key = k;
    if (!f.keys.insert(k).second)
      throw InputError(source_ + ": " + pointer() + ": duplicate key \"" + k + "\"");
    f.slot = &(*f.value)[k];
    return true;
  }

  /// Rethrows nlohmann's own exception (parse_error with its byte offset, or out_of_range).
  template <typename Exception>
  bool parse_error(std::size_t /*position*/, const std::string& /*last_token*/,
                   const Exception& e) {
    throw e;
  }

 private:
  struct Frame {
    json* value = nullptr;  ///< the open object or array
    std::set<std::string> keys{};
    std::string key{};     ///< current key of an object
    json* slot = nullptr;  ///< where the current key's value goes
  };

  /// Stores a value where the document is at; returns where it went. Pointers into an open
  /// container's parent stay valid: the parent gets no new element while a child is open.
  json* place(json&& v) {
    check_limit();
    if (frames_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    Frame& f = frames_.back();
    if (f.value->is_array()) {
      auto& elements = f.value->get_ref<json::array_t&>();
      elements.push_back(std::move(v));
      return &elements.back();
    }
    *f.slot = std::move(v);
    return f.slot;
  }

  bool add(json&& v) {
    place(std::move(v));
    return true;
  }

  bool open(json&& container) {
    if (frames_.size() >= kMaxJsonDepth)
      throw InputError(source_ + ": " + pointer() + ": JSON nested deeper than " +
                       std::to_string(kMaxJsonDepth) + " levels");
    json* at = place(std::move(container));
    frames_.push_back({at});
    return true;
  }

  bool close() {
    frames_.pop_back();
    return true;
  }

  /// Called before a value is stored: refuses one element too many in the limited array.
  void check_limit() const {
    if (!limit_ || frames_.size() != 2 || !frames_[0].value->is_object() ||
        frames_[0].key != limit_->key || !frames_[1].value->is_array())
      return;
    if (frames_[1].value->size() >= limit_->max_elements)
      throw InputError(source_ + ": /" + escape_pointer_token(limit_->key) + ": too many " +
                       std::string(limit_->what) + ": more than " +
                       std::to_string(limit_->max_elements) + " (at most " +
                       std::to_string(limit_->max_elements) +
                       (limit_->why.empty() ? std::string() : ": " + std::string(limit_->why)) +
                       "); refused while reading");
  }

  /// JSON pointer of the value about to be stored (in an object: at the current key).
  std::string pointer() const {
    std::string p;
    for (std::size_t i = 0; i < frames_.size(); ++i) {
      const Frame& f = frames_[i];
      if (f.value->is_object()) {
        p += "/" + escape_pointer_token(f.key);
      } else {
        // Inside an open child: its index; at the innermost level: the next element's.
        const std::size_t n = f.value->size();
        p += "/" + std::to_string(i + 1 < frames_.size() ? n - 1 : n);
      }
    }
    return p;
  }

  json& root_;
  const std::string& source_;
  const std::optional<TopLevelArrayLimit>& limit_;
  std::vector<Frame> frames_;
};

/// 1-based line and column of a byte offset.
std::pair<std::size_t, std::size_t> line_column(const std::string& text, std::size_t byte) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column};
}

/// nlohmann's message without its "[json.exception…] parse error at line L, column C: " prefix.
std::string strip_json_prefix(std::string what) {
  if (const auto p = what.find("] "); p != std::string::npos) what = what.substr(p + 2);
  if (what.rfind("parse error", 0) == 0) {
    if (const auto q = what.find(": "); q != std::string::npos) what = what.substr(q + 2);
  }
  return what;
}

[[noreturn]] void cannot_write(const std::string& path, const std::string& why) {
  throw InputError(path + ": cannot write the file: " + why);
}

/// Writes all of `text` to `fd`, retrying short writes and interruptions.
bool write_all(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

std::string describe_type(const nlohmann::json& v) {
  using nlohmann::json;
  switch (v.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::string: return "a string";
    case json::value_t::array: return "an array";
    case json::value_t::object: return "an object";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float: return "a number";
    default: return "an unsupported value";
  }
}

std::string number_text(double x) {
  std::ostringstream s;
  s.precision(12);
  s << x;
  return s.str();
}

nlohmann::json read_json_file(const std::string& path, const JsonFileLimits& limits) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st))
    throw InputError(
        path + ": cannot read the file: " + (ec ? ec.message() : std::string("no such file")));
  if (fs::is_directory(st)) throw InputError(path + ": cannot read the file: it is a directory");
  if (!fs::is_regular_file(st))
    throw InputError(path + ": cannot read the file: not a regular file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > limits.max_bytes)
    throw InputError(path + ": the file is too large" +
                     (limits.kind.empty() ? std::string() : " for " + std::string(limits.kind)) +
                     " (" + std::to_string(size) + " bytes, at most " +
                     std::to_string(limits.max_bytes) + ")");

  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the file: permission denied or unreadable");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read the file: read error");
  return parse_json_text(buffer.str(), path, limits.array);
}

nlohmann::json parse_json_text(const std::string& text, const std::string& source,
                               const std::optional<TopLevelArrayLimit>& limit) {
  try {
    json root;
    CheckedDomBuilder builder(root, source, limit);
    json::sax_parse(text, &builder, json::input_format_t::json, /*strict=*/true,
                    /*ignore_comments=*/false);
    return root;
  } catch (const json::parse_error& e) {
    // nlohmann's byte is 1-based and points at the last character read.
    const std::size_t at = e.byte == 0 ? 0 : e.byte - 1;
    const auto [line, column] = line_column(text, at);
    throw InputError(source + ": line " + std::to_string(line) + ", column " +
                     std::to_string(column) +
                     ": JSON syntax error: " + strip_json_prefix(e.what()));
  } catch (const json::exception& e) {  // e.g. a number too large for a double
    throw InputError(source + ": invalid JSON: " + strip_json_prefix(e.what()));
  }
}

namespace {

/// The directory `path` would be written in, after the checks every output path gets.
fs::path output_directory(const std::string& path) {
  if (path.empty()) throw InputError("cannot write the file: empty path");
  const fs::path target(path);
  const std::string name = target.filename().string();
  if (name.empty() || name == "." || name == "..") cannot_write(path, "not a file name");
  fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    cannot_write(path, "the directory " + dir.string() +
                           (fs::exists(dir, ec) ? " is not a directory" : " does not exist"));
  if (fs::is_directory(target, ec)) cannot_write(path, "it is a directory");
  return dir;
}

/// Creates a fresh temporary file beside `path` (so that a rename over it is atomic), mode 0666
/// less the umask; returns its descriptor and sets `temp` to its name.
int create_temp_beside(const std::string& path, const fs::path& dir, std::string& temp) {
  static std::atomic<unsigned long> counter{0};
  const std::string name = fs::path(path).filename().string();
  int fd = -1;
  for (int attempt = 0; attempt < kMaxTempNameTries; ++attempt) {
    temp = (dir / ("." + name + ".tmp." + std::to_string(::getpid()) + "." +
                   std::to_string(counter.fetch_add(1))))
               .string();
    fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0 || errno != EEXIST) break;
  }
  if (fd < 0)
    cannot_write(path, "cannot create a file in " + dir.string() + ": " + std::strerror(errno));
  return fd;
}

/// A temporary file is stale when the process that made it no longer runs and it has not been
/// touched for this long (a write takes milliseconds; the age also spares the files of a writer on
/// another host that shares the directory, whose process ids mean nothing here).
constexpr auto kStaleTempAge = std::chrono::minutes(10);

/// Removes the temporary files that writers of `path` killed mid-write (kill -9, power loss) left
/// beside it: ".<name>.tmp.<pid>.<n>" with <pid> not a running process and older than
/// kStaleTempAge. Best effort: whatever cannot be read or removed is left.
void remove_stale_temps(const std::string& path, const fs::path& dir) noexcept try {
  std::string prefix = ".";  // (appended piecewise: GCC 12 warns falsely on "." + string)
  prefix += fs::path(path).filename().string();
  prefix += ".tmp.";
  std::error_code ec;
  const auto now = fs::file_time_type::clock::now();
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string rest = name.substr(prefix.size());  // "<pid>.<n>"
    const std::size_t dot = rest.find('.');
    if (dot == 0 || dot == std::string::npos || dot + 1 == rest.size()) continue;
    long pid = 0;
    bool digits = dot <= 9;
    for (std::size_t i = 0; i < rest.size() && digits; ++i)
      digits = i == dot || (rest[i] >= '0' && rest[i] <= '9');
    if (!digits) continue;
    pid = std::stol(rest.substr(0, dot));
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH)
      continue;  // alive, or not ours to ask
    std::error_code stat_ec;
    if (!it->is_regular_file(stat_ec) || stat_ec) continue;
    const auto modified = it->last_write_time(stat_ec);
    if (stat_ec || now - modified < kStaleTempAge) continue;
    fs::remove(it->path(), stat_ec);
  }
} catch (...) {  // out of memory listing a directory: leave the files
}

}  // namespace

void check_output_path(const std::string& path) {
  const fs::path dir = output_directory(path);
  std::string temp;
  const int fd = create_temp_beside(path, dir, temp);
  ::close(fd);
  ::unlink(temp.c_str());
  remove_stale_temps(path, dir);
}

void write_json_atomically(const std::string& path, const nlohmann::json& j) {
  // Invalid UTF-8 in a string (e.g. a name taken from a file name) becomes U+FFFD, not a throw.
  write_text_atomically(path,
                        j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

void write_text_atomically(const std::string& path, const std::string& text) {
  const fs::path dir = output_directory(path);
  std::string temp;
  int fd = create_temp_beside(path, dir, temp);

  const auto fail = [&](const char* step) {
    const int err = errno;
    if (fd >= 0) ::close(fd);
    ::unlink(temp.c_str());
    cannot_write(path, std::string(step) + ": " + std::strerror(err));
  };
  if (!write_all(fd, text)) fail("write failed");
  if (::fsync(fd) != 0) fail("fsync failed");
  const int closed = ::close(fd);
  fd = -1;
  if (closed != 0) fail("close failed");
  if (::rename(temp.c_str(), path.c_str()) != 0) fail("rename failed");

  // Make the rename itself durable; a failure here leaves a complete file, so it is not an error.
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
}

}  // namespace cellsched::io
