#include "cellsched/ga/state.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <vector>

#include "cellsched/ga/operators.hpp"
#include "cellsched/json_pointer.hpp"

namespace cellsched::ga::state {

namespace {

std::string type_name(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::object: return "an object";
    case Json::value_t::array: return "an array";
    case Json::value_t::string: return "a string";
    case Json::value_t::boolean: return "a boolean";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned: return "an integer";
    case Json::value_t::number_float: return "a number";
    default: return "a value of another type";
  }
}

}  // namespace

Json real(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  char* at = buf;
  if (std::signbit(v)) *at++ = '-';
  *at++ = '0';
  *at++ = 'x';
  const auto r = std::to_chars(at, buf + sizeof buf, std::fabs(v), std::chars_format::hex);
  return std::string(buf, r.ptr);
}

Json word(std::uint64_t v) {
  char buf[19] = {'0', 'x'};
  static constexpr char kDigits[] = "0123456789abcdef";
  for (int i = 0; i < 16; ++i) buf[2 + i] = kDigits[(v >> (60 - 4 * i)) & 0xF];
  return std::string(buf, 18);
}

Json rng(const Rng& r) {
  Json out = Json::array();
  for (std::uint64_t w : r.state()) out.push_back(word(w));
  return out;
}

Json chromosome(const Chromosome& c) {
  Json cfg = Json::array(), split = Json::array();
  for (std::uint8_t g : c.cfg) cfg.push_back(int{g});
  for (std::uint8_t b : c.split) split.push_back(int{b});
  Json out = {{"seq", c.seq}, {"cfg", std::move(cfg)}, {"split", std::move(split)}};
  if (!c.priority.empty()) {  // `wait` mode only, so other states keep their bytes
    Json priority = Json::array();
    for (std::uint8_t g : c.priority) priority.push_back(int{g});
    out["priority"] = std::move(priority);
  }
  return out;
}

Json evaluation(const Evaluation& e, int n_robots) {
  Json robots = Json::array();
  for (int b = 0; b < n_robots; ++b) robots.push_back(real(e.robot_cycle_time[b]));
  Json out = {{"objective", real(e.objective)},
              {"cycle_time", real(e.cycle_time)},
              {"robot_cycle_time", std::move(robots)},
              {"collisions", e.collisions},
              {"unreachable", e.unreachable}};
  // Written only where there are some, so checkpoints of cells without obstacles keep their bytes.
  if (e.obstacle_collisions > 0) out["obstacle_collisions"] = e.obstacle_collisions;
  return out;
}

std::uint64_t fnv1a64(std::string_view bytes) noexcept {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001B3ULL;
  }
  return h;
}

std::string hash_text(std::string_view bytes) {
  return "fnv1a64:" + word(fnv1a64(bytes)).get<std::string>().substr(2);
}

void Reader::fail(const std::string& what) const {
  throw InputError(cellsched::at("", pointer_.empty() ? std::string("/") : pointer_), what);
}

Reader Reader::at(std::string_view key) const {
  if (!j_->is_object()) fail("expected an object, got " + type_name(*j_));
  const auto it = j_->find(key);
  if (it == j_->end()) fail("missing \"" + std::string(key) + "\"");
  return Reader(*it, pointer_ + "/" + escape_pointer_token(key));
}

Reader Reader::at(std::size_t i) const {
  if (!j_->is_array()) fail("expected an array, got " + type_name(*j_));
  if (i >= j_->size()) fail("expected at least " + std::to_string(i + 1) + " elements");
  return Reader((*j_)[i], pointer_ + "/" + std::to_string(i));
}

std::size_t Reader::size() const {
  if (!j_->is_array()) fail("expected an array, got " + type_name(*j_));
  return j_->size();
}

void Reader::expect_size(std::size_t n) const {
  if (size() != n)
    fail("expected " + std::to_string(n) + " elements, got " + std::to_string(j_->size()));
}

bool Reader::has(std::string_view key) const { return j_->is_object() && j_->contains(key); }

std::int64_t Reader::integer(std::int64_t lo, std::int64_t hi) const {
  const std::string range = " in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (j_->is_number_unsigned()) {
    const auto v = j_->get<std::uint64_t>();
    if (v > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()) ||
        static_cast<std::int64_t>(v) > hi || static_cast<std::int64_t>(v) < lo)
      fail("expected an integer" + range + ", got " + std::to_string(v));
    return static_cast<std::int64_t>(v);
  }
  if (!j_->is_number_integer()) fail("expected an integer" + range + ", got " + type_name(*j_));
  const auto v = j_->get<std::int64_t>();
  if (v < lo || v > hi) fail("expected an integer" + range + ", got " + std::to_string(v));
  return v;
}

bool Reader::boolean() const {
  if (!j_->is_boolean()) fail("expected true or false, got " + type_name(*j_));
  return j_->get<bool>();
}

std::string Reader::string() const {
  if (!j_->is_string()) fail("expected a string, got " + type_name(*j_));
  return j_->get<std::string>();
}

double Reader::real() const {
  if (!j_->is_string()) fail("expected a hex-float string, got " + type_name(*j_));
  const std::string& s = j_->get_ref<const std::string&>();
  if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
  if (s == "inf") return std::numeric_limits<double>::infinity();
  if (s == "-inf") return -std::numeric_limits<double>::infinity();
  std::string_view digits = s;
  const bool negative = !digits.empty() && digits.front() == '-';
  if (negative) digits.remove_prefix(1);
  double v = 0;
  const bool prefixed = digits.size() > 2 && digits[0] == '0' && digits[1] == 'x';
  if (prefixed) digits.remove_prefix(2);
  const auto r =
      std::from_chars(digits.data(), digits.data() + digits.size(), v, std::chars_format::hex);
  if (!prefixed || r.ec != std::errc() || r.ptr != digits.data() + digits.size() ||
      !std::isfinite(v))
    fail("expected a hex float such as \"0x1.8p+1\", got \"" + s + "\"");
  return negative ? -v : v;
}

std::uint64_t Reader::word() const {
  if (!j_->is_string()) fail("expected a \"0x…\" word, got " + type_name(*j_));
  const std::string& s = j_->get_ref<const std::string&>();
  std::uint64_t v = 0;
  const bool shaped = s.size() == 18 && s[0] == '0' && s[1] == 'x';
  const auto r = shaped ? std::from_chars(s.data() + 2, s.data() + s.size(), v, 16)
                        : std::from_chars_result{s.data(), std::errc::invalid_argument};
  if (!shaped || r.ec != std::errc() || r.ptr != s.data() + s.size())
    fail("expected \"0x\" and 16 hex digits, got \"" + s + "\"");
  return v;
}

Rng Reader::rng() const {
  expect_size(4);
  Rng::State s{};
  for (std::size_t i = 0; i < 4; ++i) s[i] = at(i).word();
  if (s[0] == 0 && s[1] == 0 && s[2] == 0 && s[3] == 0) fail("a random stream cannot be all zero");
  Rng r;
  r.set_state(s);
  return r;
}

Chromosome Reader::chromosome(int n_tasks, int n_robots, int priority_genes) const {
  Chromosome c;
  const Reader seq = at("seq"), cfg = at("cfg"), split = at("split");
  const auto n = static_cast<std::size_t>(n_tasks);
  const SplitShape shape = split_shape(n_robots, n_tasks);
  seq.expect_size(n);
  cfg.expect_size(n);
  split.expect_size(static_cast<std::size_t>(shape.length));
  std::vector<bool> seen(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    const int t = seq.at(i).int_in(0, n_tasks - 1);
    if (seen[static_cast<std::size_t>(t)])
      seq.at(i).fail("task index " + std::to_string(t) + " appears twice");
    seen[static_cast<std::size_t>(t)] = true;
    c.seq.push_back(t);
    c.cfg.push_back(static_cast<std::uint8_t>(cfg.at(i).int_in(0, 7)));
  }
  for (std::size_t i = 0; i < static_cast<std::size_t>(shape.length); ++i)
    c.split.push_back(static_cast<std::uint8_t>(split.at(i).int_in(0, shape.values - 1)));
  if (priority_genes > 0) {  // `wait` mode (MODEL.md §5)
    const Reader priority = at("priority");
    priority.expect_size(static_cast<std::size_t>(priority_genes));
    for (std::size_t i = 0; i < static_cast<std::size_t>(priority_genes); ++i)
      c.priority.push_back(static_cast<std::uint8_t>(priority.at(i).int_in(0, shape.values - 1)));
  }
  if (!is_valid(c, n_tasks, n_robots))
    fail("not a chromosome for " + std::to_string(n_tasks) + " tasks");
  return c;
}

Evaluation Reader::evaluation(int n_robots) const {
  Evaluation e;
  e.objective = at("objective").real();
  if (!(e.objective >= 0)) at("objective").fail("expected an objective of 0 or more");
  e.cycle_time = at("cycle_time").real();
  if (!(e.cycle_time >= 0)) at("cycle_time").fail("expected a cycle time of 0 s or more");
  const Reader robots = at("robot_cycle_time");
  robots.expect_size(static_cast<std::size_t>(n_robots));
  for (int b = 0; b < n_robots; ++b)
    e.robot_cycle_time[b] = robots.at(static_cast<std::size_t>(b)).real();
  e.collisions = at("collisions").int_in(0, std::numeric_limits<int>::max());
  e.unreachable = at("unreachable").int_in(0, std::numeric_limits<int>::max());
  if (has("obstacle_collisions"))
    e.obstacle_collisions = at("obstacle_collisions").int_in(0, std::numeric_limits<int>::max());
  return e;
}

}  // namespace cellsched::ga::state
