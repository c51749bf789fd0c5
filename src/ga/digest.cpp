#include "digest.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <type_traits>

namespace cellsched::ga {

namespace {

/// Fixed-width numbers appended in native byte order.
class ByteWriter {
 public:
  explicit ByteWriter(std::string& out) : out_(out) {}

  template <typename T>
  void put(T v) {
    static_assert(std::is_arithmetic_v<T>);
    char raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    out_.append(raw, sizeof(T));
  }
  void count(std::size_t n) {
    if (n > std::numeric_limits<std::uint32_t>::max())
      throw std::length_error("an island digest holds more than 2^32 entries");
    put(static_cast<std::uint32_t>(n));
  }
  void bytes(const std::vector<std::uint8_t>& v) {
    count(v.size());
    out_.append(v.begin(), v.end());
  }
  void chromosome(const Chromosome& c) {
    count(c.seq.size());
    for (const int task : c.seq) {
      if (task < 0 || task > std::numeric_limits<std::uint16_t>::max())
        throw std::length_error("a task index does not fit an island digest");
      put(static_cast<std::uint16_t>(task));
    }
    bytes(c.cfg);
    bytes(c.split);
    bytes(c.priority);  // `wait` mode's priority genes (empty otherwise)
  }
  void evaluation(const Evaluation& e, int n_robots) {
    put(e.objective);
    put(e.cycle_time);
    for (int b = 0; b < n_robots; ++b) put(e.robot_cycle_time[static_cast<std::size_t>(b)]);
    put(static_cast<std::int32_t>(e.collisions));
    put(static_cast<std::int32_t>(e.obstacle_collisions));
    put(static_cast<std::int32_t>(e.unreachable));
  }

 private:
  std::string& out_;
};

/// The reading side of ByteWriter; a digest cut short is a bug (std::length_error).
class ByteReader {
 public:
  ByteReader(std::string_view in, std::size_t& at) : in_(in), at_(at) {}

  template <typename T>
  T get() {
    static_assert(std::is_arithmetic_v<T>);
    if (in_.size() - at_ < sizeof(T)) throw std::length_error("an island digest is cut short");
    T v;
    std::memcpy(&v, in_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  std::size_t count() { return get<std::uint32_t>(); }
  std::vector<std::uint8_t> bytes() {
    const std::size_t n = count();
    if (in_.size() - at_ < n) throw std::length_error("an island digest is cut short");
    std::vector<std::uint8_t> v(in_.begin() + static_cast<std::ptrdiff_t>(at_),
                                in_.begin() + static_cast<std::ptrdiff_t>(at_ + n));
    at_ += n;
    return v;
  }
  Chromosome chromosome() {
    Chromosome c;
    c.seq.resize(count());
    for (int& task : c.seq) task = get<std::uint16_t>();
    c.cfg = bytes();
    c.split = bytes();
    c.priority = bytes();
    return c;
  }
  Evaluation evaluation(int n_robots) {
    Evaluation e;
    e.objective = get<double>();
    e.cycle_time = get<double>();
    for (int b = 0; b < n_robots; ++b) e.robot_cycle_time[static_cast<std::size_t>(b)] = get<double>();
    e.collisions = get<std::int32_t>();
    e.obstacle_collisions = get<std::int32_t>();
    e.unreachable = get<std::int32_t>();
    return e;
  }

 private:
  std::string_view in_;
  std::size_t& at_;
};

}  // namespace

Migrants migrants_of(const Island& island, int count) {
  Migrants m;
  for (const int i : island.best_distinct(count)) {
    m.members.push_back(island.members()[i]);
    m.evaluations.push_back(island.evaluations()[i]);
  }
  return m;
}

void write_digest(const Island& island, int after, std::string& out) {
  ByteWriter w(out);
  w.put(static_cast<std::int32_t>(island.generation()));
  const auto newer = [after](const auto& record) { return record.generation > after; };
  const std::vector<IslandGeneration>& log = island.log();
  const auto rows = std::find_if(log.begin(), log.end(), newer);
  w.count(static_cast<std::size_t>(log.end() - rows));
  for (auto row = rows; row != log.end(); ++row) {
    w.put(static_cast<std::int32_t>(row->generation));
    w.put(row->best);
    w.put(row->mean);
    w.put(row->evaluations);
    w.put(row->cache_hits);
  }
  const std::span<const Improvement> kept = island.improvements();
  const auto found = std::find_if(kept.begin(), kept.end(), newer);
  w.count(static_cast<std::size_t>(kept.end() - found));
  for (auto i = found; i != kept.end(); ++i) {
    w.put(static_cast<std::int32_t>(i->generation));
    w.chromosome(i->chromosome);
    w.evaluation(i->evaluation, island.n_robots());
  }
}

void write_migrants(const Migrants& migrants, int n_robots, std::string& out) {
  ByteWriter w(out);
  w.count(migrants.members.size());
  for (std::size_t m = 0; m < migrants.members.size(); ++m) {
    w.chromosome(migrants.members[m]);
    w.evaluation(migrants.evaluations[m], n_robots);
  }
}

void read_digest(std::string_view bytes, std::size_t& at, Island& island) {
  ByteReader r(bytes, at);
  const int generation = r.get<std::int32_t>();
  std::vector<IslandGeneration> log(r.count());
  for (IslandGeneration& row : log) {
    row.generation = r.get<std::int32_t>();
    row.best = r.get<double>();
    row.mean = r.get<double>();
    row.evaluations = r.get<std::int64_t>();
    row.cache_hits = r.get<std::int64_t>();
  }
  std::vector<Improvement> improvements(r.count());
  for (Improvement& i : improvements) {
    i.generation = r.get<std::int32_t>();
    i.chromosome = r.chromosome();
    i.evaluation = r.evaluation(island.n_robots());
  }
  island.follow(generation, log, improvements);
}

Migrants read_migrants(std::string_view bytes, std::size_t& at, int n_robots) {
  ByteReader r(bytes, at);
  Migrants m;
  m.members.resize(r.count());
  m.evaluations.resize(m.members.size());
  for (std::size_t k = 0; k < m.members.size(); ++k) {
    m.members[k] = r.chromosome();
    m.evaluations[k] = r.evaluation(n_robots);
  }
  return m;
}

}  // namespace cellsched::ga
