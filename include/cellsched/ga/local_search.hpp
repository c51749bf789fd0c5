// Local search of the memetic preset (MODEL.md §6a) on decoded schedules: 2-opt and or-opt within
// a robot, relocate and swap between the robots, exact configuration choice per tour
// (config_choice.hpp), and tour rotations/reversals that change only the timeline.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "cellsched/evaluator.hpp"
#include "cellsched/ga/random.hpp"
#include "cellsched/schedule.hpp"

namespace cellsched::ga {

/// Screened time changes smaller than this (s) do not count as improvements.
inline constexpr double kLocalSearchEpsilon = 1e-9;
/// From this many tasks on, moves are screened only where they join neighbours (MODEL.md §6a).
inline constexpr int kNeighbourListMinTasks = 64;
/// Nearest tasks (Euclidean, between task positions) each task lists as its neighbours.
inline constexpr int kNeighbours = 10;
/// Below kNeighbourListMinTasks: tours of 4 … this many visits are re-optimised exactly (§6a).
inline constexpr int kExactTourMaxTasks = 10;

/// Robot `robot`'s closed tour of least cycle time over `tasks` (each reachable by it, at most
/// kMaxTasks of the exact solver), every order and valid configuration considered: Held–Karp
/// over the tasks (the exact solver's tables, single-precision move times), times filled.
RobotTour exact_tour(const Problem& problem, int robot, std::span<const int> tasks);

/// Ruin and recreate (MODEL.md §6a): `k` distinct visited tasks drawn from rng (never the last
/// visit of a robot when there are two robots) taken out of s, then put back one at a time in
/// draw order, each at the robot (that reaches it), place and configuration of least screened
/// (T, Σ t_β), first in robot, place, configuration order on ties; with an evaluator, the best
/// by E (then Σ t_β) of the 3 least screened places, evaluated in full. Times recomputed.
void ruin_recreate(const Problem& problem, Schedule& s, int k, Rng& rng,
                   const BatchEvaluator* evaluator = nullptr);

/// Sum of the closed tour's move times Σ τ over node indices p·8 + k (0 for fewer than 2 nodes).
double tour_move_time(const RobotTables& t, std::span<const int> nodes) noexcept;

/// Change of Σ τ when nodes[i…j] (0 ≤ i < j < m) are reversed in the closed tour. O(1).
double two_opt_delta(const RobotTables& t, std::span<const int> nodes, int i, int j) noexcept;
/// Change of Σ τ when nodes[i…i+len−1] moves (reversed if asked) between r_q and r_{q+1}. O(1).
double or_opt_delta(const RobotTables& t, std::span<const int> nodes, int i, int len, int q,
                    bool reversed) noexcept;
/// Applies that or-opt move; returns the new tour.
std::vector<int> apply_or_opt(std::span<const int> nodes, int i, int len, int q, bool reversed);
/// Change of Σ τ when nodes[i] is removed from the closed tour. O(1).
double removal_delta(const RobotTables& t, std::span<const int> nodes, int i) noexcept;
/// Change of Σ τ when `node` is inserted after nodes[j] (0 ≤ j < m; any j for m = 0). O(1).
double insertion_delta(const RobotTables& t, std::span<const int> nodes, int j, int node) noexcept;
/// Change of Σ τ when nodes[i] is replaced by `node`. O(1).
double replacement_delta(const RobotTables& t, std::span<const int> nodes, int i,
                         int node) noexcept;

/// Counters of one improve() call (or a sum of them).
struct LocalSearchStats {
  std::int64_t screened = 0;  ///< moves whose time change was computed
  std::int64_t checked = 0;   ///< candidates evaluated in full (collisions)
  std::int64_t accepted = 0;  ///< moves taken
  std::int64_t rejected = 0;  ///< candidates refused for adding collisions
  LocalSearchStats& operator+=(const LocalSearchStats& o) noexcept;
};

/// i mod m in [0, m) for m > 0 (a tour's visit index, cyclic); without a division for
/// −m ≤ i < 2m, the screens' common case.
inline int cyclic_index(int i, int m) noexcept {
  if (i < 0)
    i += m;
  else if (i >= m)
    i -= m;
  return i >= 0 && i < m ? i : ((i % m) + m) % m;
}

/// (T, t_1 + t_2) ordering with kLocalSearchEpsilon slack: true when a is strictly better.
bool better_times(double max_a, double sum_a, double max_b, double sum_b) noexcept;
/// Whether evaluation a beats b: lower E, then (on equal E) lower t_1 + t_2.
bool better(const Evaluation& a, const Evaluation& b) noexcept;

/// Local search over one problem; holds scratch buffers, so one instance per thread.
class LocalSearch {
 public:
  /// The evaluator must check collisions as the result will be judged (normally the cell's).
  explicit LocalSearch(const BatchEvaluator& evaluator);

  /// Improves `c` in place (at most `max_checks` evaluations) and returns its evaluation. `deep`
  /// (large cells only; below kNeighbourListMinTasks every search is): after the descent, the
  /// move-by-move search screens every move and tries every candidate (MODEL.md §6a).
  Evaluation improve(Chromosome& c, int max_checks, LocalSearchStats* stats = nullptr,
                     bool deep = false);

  /// Best configurations for every tour of s (times recomputed).
  void choose_all_configs(Schedule& s) const;

  /// Large cells (N ≥ kNeighbourListMinTasks): the descent by screened times alone, with
  /// don't-look bits, from s to a schedule where no screened move improves (T, Σ t_β), with
  /// fixed configurations except those the moves set (no collisions, no full evaluation); returns
  /// the moves taken. The slow oracle of the incremental rescreening (tests).
  int descend_screened(Schedule& s);
  /// Improving moves a full screening of s finds (every anchor; the neighbourhood of §6a).
  int count_improving(const Schedule& s);

 private:
  /// The neighbourhoods (the meaning of a candidate's fields is at each value in the .cpp).
  enum class MoveKind : std::uint8_t { two_opt, or_opt, relocate, swap, rotate, reconfig };
  struct Candidate {
    double max_time = 0, sum_time = 0;  ///< screened (T, t_1 + t_2)
    MoveKind kind = MoveKind::two_opt;  ///< which neighbourhood
    std::uint8_t robot = 0;             ///< the robot moved from (or reversed)
    std::uint8_t to = 0;                ///< relocate, swap: the other robot
    std::uint8_t config_a = 0, config_b = 0;
    std::uint8_t reversed = 0;
    int i = 0, j = 0, len = 0;
  };

  /// The current schedule's robot times and its (T, Σ t_β).
  struct Times {
    double robot[kMaxRobots];
    double max, sum;
  };
  Times times_of(const Evaluation& e) const noexcept;
  /// (T, Σ t_β) of `now` with robot a's time ta and b's tb (b = −1: only a changes).
  std::pair<double, double> max_and_sum(const Times& now, int a, double ta, int b,
                                        double tb) const noexcept;

  /// Screens every move of s and leaves the improving ones in candidates_, best first.
  void screen(const Schedule& s, const Evaluation& e);
  void screen(const Schedule& s, const Times& now);
  /// Every 2-opt, or-opt, relocation and swap of s offered (nodes_ loaded), unsorted.
  void screen_moves(const Schedule& s, const Times& now);
  /// nodes_, and from kNeighbourListMinTasks on position_ and robot_of_, for s.
  void load(const Schedule& s);
  /// Large cells: only the moves anchored at `task` (its 2-opts either side, the or-opt segments
  /// it begins or ends, its relocations, its swaps either way) into candidates_, unsorted.
  void screen_anchor(const Schedule& s, int task, const Times& now);
  /// Times of s's tours (their cycle_time fields).
  Times times_of(const Schedule& s) const noexcept;
  /// Don't-look bits: queues (in tour order) the tasks of s whose signature (its node and its
  /// two tour neighbours' nodes) differs from sig_, and updates sig_.
  void activate_changed(const Schedule& s);
  /// Clears the queue and the signatures, then queues every visited task of s in tour order.
  void reset_bits(const Schedule& s);
  void activate(int task);
  /// Takes screened moves on `next` until `limit` are taken or no unfrozen anchor has a screened
  /// move that improves; returns how many were taken. The queue carries over between calls. With
  /// a trail: the schedule after each move into it, each move's anchor into trail_anchors_.
  int descend_unchecked(Schedule& next, int limit, std::vector<Schedule>* trail = nullptr);
  /// Counts a screened move (robot a at ta, b at tb); keeps it when its (T, Σ t_β) beats `now`.
  void offer(const Times& now, int a, double ta, int b, double tb, const Candidate& c);
  /// 2-opt and or-opt within robot b's tour (only ≥ 0: the moves anchored at visit `only`).
  void screen_within(const Schedule& s, int b, Times now, int only = -1);
  /// Relocations of a visit of robot a (only ≥ 0: of visit `only`) to robot b.
  void screen_relocations(const Schedule& s, int a, int b, Times now, int only = -1);
  /// Swaps of a visit of robot a (only ≥ 0: visit `only`) with one of robot b.
  void screen_swaps(const Schedule& s, int a, int b, Times now, int only = -1);
  /// Collision repairs (rotations, reversals, one visit's configuration; below
  /// kNeighbourListMinTasks also screen_slack_repairs) into candidates_.
  void screen_repairs(const Schedule& s, const Evaluation& e);
  /// The moves of screen() that do not lengthen T (robots with slack reordered, given or taken
  /// tasks), appended to candidates_.
  void screen_slack_repairs(const Schedule& s, const Times& now);
  /// Orders candidates_ by (T, t_1 + t_2), stably: a heap in order_ that take_first pops.
  void sort_candidates();
  /// Whether the move joining the tasks of nodes a and b is screened (always below the size).
  bool joins(int node_a, int node_b) const noexcept {
    return !listed() || near_[static_cast<std::size_t>(node_a / kConfigs) * problem_.n_tasks() +
                              node_b / kConfigs] != 0;
  }
  /// Whether screening is restricted to the neighbour lists: large cells, except a deep search's
  /// move-by-move phase.
  bool listed() const noexcept { return !near_.empty() && !deep_; }
  /// Whether candidate x comes before y: (T, t_1 + t_2), then screening order.
  bool precedes(int x, int y) const noexcept;
  /// Evaluates candidates_ in order and takes the first that `accept(new, current)` allows.
  /// `no_more_penalties`: accept refuses every candidate with more penalties than e, so its
  /// collisions need only be counted that far (evaluate_against).
  template <class Accept>
  bool take_first(Schedule& s, Evaluation& e, int max_checks, LocalSearchStats& st,
                  const Accept& accept, bool no_more_penalties = false);
  /// From kNeighbourListMinTasks on: moves taken by screened times, batches checked in full.
  void descend_in_batches(Schedule& s, Evaluation& e, int max_checks, LocalSearchStats& st);
  /// Best configurations for the tours of s after a move, taken when they gain and add nothing.
  void reoptimise_configs(Schedule& s, Evaluation& e, int max_checks, LocalSearchStats& st);
  /// Below kNeighbourListMinTasks, once per improve() (at its first local optimum): every tour
  /// of 4…kExactTourMaxTasks visits replaced by its exact_tour, all at once, then (if refused)
  /// one robot at a time; taken when (T, Σ t_β) falls and the penalties do not rise. Whether
  /// one was taken.
  bool reoptimise_tours(Schedule& s, Evaluation& e, int max_checks, LocalSearchStats& st);
  /// Below kNeighbourListMinTasks: the best-ranked move of the last round refused for adding
  /// penalties, repaired (screen_repairs, taken when E falls, at most 24 evaluations within
  /// max_checks); taken when its penalties are back to the current ones and (T, Σ t_β) still falls.
  bool rescue_rejected(Schedule& s, Evaluation& e, int max_checks, LocalSearchStats& st);
  Schedule apply(const Schedule& s, const Candidate& c) const;
  Evaluation evaluate(const Schedule& s) const;
  /// A candidate that is taken only if its penalties do not exceed `current`'s: large cells count
  /// its robot collisions only up to current's penalties + 1 (more are refused all the same),
  /// smaller cells in full (the rescue keeps refused candidates' counts).
  Evaluation evaluate_against(const Schedule& s, const Evaluation& current) const;

  const BatchEvaluator& evaluator_;
  const Problem& problem_;
  std::vector<Candidate> candidates_;
  std::vector<int> order_;          ///< heap of candidates_ not yet tried
  std::vector<std::uint8_t> near_;  ///< [p·N + q]: q among p's neighbours or p among q's; empty
                                    ///< below kNeighbourListMinTasks (every move screened)
  std::vector<std::vector<int>> near_list_;  ///< [p]: the q with near_[p·N + q], ascending
  std::vector<int> position_;  ///< [task]: its visit's index in its robot's tour (load())
  std::vector<int> robot_of_;  ///< [task]: its robot (−1: not visited; load())
  std::vector<std::array<int, 3>> sig_;  ///< [task]: signatures() when last looked at
  std::vector<int> queue_;               ///< tasks to look at (don't-look bit off), FIFO
  std::size_t queue_head_ = 0;
  std::vector<std::uint8_t> queued_;  ///< [task]: in queue_
  std::vector<std::uint8_t> frozen_;  ///< [task]: its best move was found to add penalties
  std::vector<int> trail_anchors_;    ///< descend_unchecked's anchors of the trail's moves
  std::vector<int> scratch_;   ///< sorted positions or keys of one screening step
  /// Large cells: the sorted distinct visit indices (mod m) k + d, d ∈ `offsets`, over the visits
  /// k of robot b whose tasks neighbour `task`, into scratch_.
  void neighbour_positions(int b, int task, std::span<const int> offsets);
  /// Large cells: the sorted visit indices in robot b's tour of the tasks that neighbour `task`,
  /// computed once per load().
  const std::vector<int>& neighbour_places(int b, int task);
  std::vector<std::vector<int>> places_;      ///< [b·N + task]: neighbour_places, when loaded
  std::vector<std::uint64_t> places_loaded_;  ///< [b·N + task]: the load() it was computed at
  std::uint64_t loads_ = 0;                   ///< load() calls so far
  int robots_ = 2;
  bool deep_ = false;  ///< improve(…, deep)'s move-by-move phase: every move, every candidate
  bool repairing_ = false;     ///< offer() keeps moves that do not lengthen T (screen_slack_repairs)
  Schedule rejected_;         ///< take_first's best-ranked refused move (has_rejected_)
  Evaluation rejected_eval_;
  bool has_rejected_ = false;
  bool tours_reoptimised_ = false;  ///< reoptimise_tours ran in this improve() call
  std::vector<int> nodes_[kMaxRobots];
  std::int64_t screened_ = 0;
};

}  // namespace cellsched::ga
