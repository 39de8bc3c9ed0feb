#include "sparse_nav/core/slam/relocalizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace sparse_nav::core {

std::string RelocalizerConfig::validate() const {
  if (levels < 0 || levels > 10) return "relocalizer levels must be in [0, 10]";
  if (leaf_level < 0 || leaf_level > levels) return "relocalizer leaf_level must be in [0, levels]";
  if (!(max_points >= 10)) return "relocalizer max_points must be >= 10";
  if (!(min_yaw_step > 1e-4) || !(max_yaw_step >= min_yaw_step) || max_yaw_step > 0.2)
    return "relocalizer yaw steps must satisfy 1e-4 < min <= max <= 0.2 rad";
  if (!(min_score > 0.0 && min_score <= 1.0)) return "relocalizer min_score must be in (0, 1]";
  if (!(ambiguity_ratio > 0.0 && ambiguity_ratio <= 1.0))
    return "relocalizer ambiguity_ratio must be in (0, 1]";
  if (max_nodes < 1) return "relocalizer max_nodes must be >= 1";
  if (!(ambiguity_xy >= 0.0) || !(ambiguity_yaw >= 0.0))
    return "relocalizer ambiguity_xy / ambiguity_yaw must be >= 0";
  if (max_candidates < 2) return "relocalizer max_candidates must be >= 2";
  if (!std::isfinite(free_margin) || free_margin > 5.0)
    return "relocalizer free_margin must be finite and <= 5 m (< 0: off)";
  return {};
}

RelocalizationWindow wholeMapWindow(const ScorePyramid& pyramid) {
  RelocalizationWindow w;
  const Eigen::Vector2d c = 0.5 * (pyramid.lo() + pyramid.hi());
  w.center = Pose2(c.x(), c.y(), 0.0);
  w.xy = 0.5 * (pyramid.hi() - pyramid.lo()).maxCoeff() + pyramid.resolution();
  w.yaw = M_PI;
  return w;
}

namespace {

struct Block {
  int score = 0;
  int yaw = 0;  ///< index into the yaw table
  int i = 0, j = 0;
};

/// A top-level block as the sorted list of roots holds it (8 bytes, not a Block's 16: the list
/// has a root per allowed top block and yaw, ~800 k on the campus log's whole-map searches):
/// key = (number of its block among the allowed ones, row-major) * yaws + yaw.
struct Root {
  int score = 0;
  std::uint32_t key = 0;
};

/// The allowed top blocks' offsets (i, j), row-major, and the roots' scores.
struct Roots {
  std::vector<Eigen::Vector2i> blocks;
  std::vector<Root> roots;
  int yaws = 0;
  Block block(const Root& r) const {
    Block b;
    b.score = r.score;
    b.yaw = static_cast<int>(r.key % static_cast<std::uint32_t>(yaws));
    const Eigen::Vector2i& ij = blocks[r.key / static_cast<std::uint32_t>(yaws)];
    b.i = ij.x();
    b.j = ij.y();
    return b;
  }
};

/// One branch-and-bound pass that visits every leaf scoring at least
/// max(bar, ceil(ratio * best so far)), and keeps them (they are few: the bar follows the best).
class Search {
 public:
  Search(const ScorePyramid& pyr, const std::vector<std::vector<Eigen::Vector2i>>& cells,
         const std::vector<double>& yaws, const Pose2& center, int n, long max_nodes,
         int leaf_level)
      : pyr_(pyr),
        cells_(cells),
        yaws_(yaws),
        center_(center),
        n_(n),
        max_nodes_(max_nodes),
        leaf_level_(leaf_level),
        views_(pyr.views()),
        allowed_view_(pyr.allowedView()) {
    const double r = pyr.resolution();
    cx_ = static_cast<int>(std::floor(center.x / r)) - pyr.minX();
    cy_ = static_cast<int>(std::floor(center.y / r)) - pyr.minY();
    // Every block's offsets are -n + multiples of its size: one lattice from (cx - n, cy - n).
    allowed_blocks_ = pyr.allowedBlocks(cx_ - n, cy_ - n, 2 * n);
  }

  /// Sum of pyr_.at(h, ...) under the points: the hot loop (~170 reads per node, each at
  /// another place), read through the level's flat view (no branch per read; a cache of the
  /// last tile mispredicted its tile changes and cost ~2.8x a dense grid's reads).
  int score(int h, int yaw, int i, int j) {
    ++nodes;
    const ScorePyramid::View& level = views_[static_cast<std::size_t>(h)];
    const int gi = i + pyr_.minX(), gj = j + pyr_.minY();
    int s = 0;
    for (const Eigen::Vector2i& c : cells_[static_cast<std::size_t>(yaw)])
      s += level.atGlobal(c.x() + gi, c.y() + gj);
    return s;
  }
  /// The scores of the four level-h blocks at (i, j), (i + d, j), (i, j + d), (i + d, j + d)
  /// in one pass over the points (their reads share tile rows and columns); `count` of them
  /// are nodes (the others' sums are not used).
  void score4(int h, int yaw, int i, int j, int d, int count, int* out) {
    nodes += count;
    const ScorePyramid::View& level = views_[static_cast<std::size_t>(h)];
    const int gi = i + pyr_.minX(), gj = j + pyr_.minY();
    int s[4] = {0, 0, 0, 0};
    for (const Eigen::Vector2i& c : cells_[static_cast<std::size_t>(yaw)])
      level.add4(c.x() + gi, c.y() + gj, d, s);
    std::copy(s, s + 4, out);
  }
  /// Translation offset (i, j) of a level-h block: may the robot stand somewhere in it?
  bool allowed(int h, int i, int j) const {
    if (!pyr_.hasAllowed()) return true;
    const int x = cx_ + i, y = cy_ + j;  // the block's corner, a local pyramid cell
    if (x < 0 || y < 0 || x >= pyr_.width() || y >= pyr_.height()) return false;
    if (h == 0) return allowed_view_.atGlobal(x + pyr_.minX(), y + pyr_.minY()) != 0;
    return allowed_blocks_.at(h, (i + n_) >> h, (j + n_) >> h);
  }
  /// The centre of the leaf block at offset (i, j) (a single cell's corner at leaf level 0,
  /// as the cells are offsets from the window's centre).
  Pose2 leafPose(int yaw, int i, int j) const {
    const double r = pyr_.resolution();
    const double half = leaf_level_ > 0 ? 0.5 * ((1 << leaf_level_) - 1) : 0.0;
    return Pose2(center_.x + (i + half) * r, center_.y + (j + half) * r,
                 normalizeAngle(yaws_[yaw]));
  }
  void run(const Roots& roots, int bar, double ratio) {
    bar_ = bar;
    ratio_ = ratio;
    for (const Root& r : roots.roots) {
      if (r.score < currentBar() || truncated) break;  // sorted: no later root can reach it
      descend(roots.block(r), pyr_.levels());
    }
  }
  /// The leaves visited that reached the bar at their time, any order.
  const std::vector<Block>& leaves() const { return leaves_; }
  int best() const { return best_; }
  long nodes = 0;
  bool truncated = false;

 private:
  int currentBar() const {
    return std::max(bar_, static_cast<int>(std::ceil(ratio_ * static_cast<double>(best_))));
  }
  void descend(const Block& b, int h) {
    if (b.score < currentBar() || truncated) return;
    if (nodes > max_nodes_) {
      truncated = true;
      return;
    }
    if (h == leaf_level_) {
      if (b.i < -n_ || b.i > n_ || b.j < -n_ || b.j > n_) return;
      leaves_.push_back(b);
      best_ = std::max(best_, b.score);
      return;
    }
    const int s = 1 << (h - 1);
    Block kids[4];
    int k = 0;
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di) {
        Block& c = kids[k];
        c.yaw = b.yaw;
        c.i = b.i + di * s;
        c.j = b.j + dj * s;
        if (c.i > n_ || c.j > n_ || !allowed(h - 1, c.i, c.j)) continue;
        c.score = 2 * dj + di;  // its place in score4's order, until scored
        ++k;
      }
    if (k >= 3) {  // the four in one pass (the others' sums unused)
      int sums[4];
      score4(h - 1, b.yaw, b.i, b.j, s, k, sums);
      for (int q = 0; q < k; ++q) kids[q].score = sums[kids[q].score];
    } else {
      for (int q = 0; q < k; ++q) kids[q].score = score(h - 1, b.yaw, kids[q].i, kids[q].j);
    }
    for (int a = 1; a < k; ++a)  // best first (insertion sort of at most 4)
      for (int q = a; q > 0 && kids[q].score > kids[q - 1].score; --q)
        std::swap(kids[q], kids[q - 1]);
    for (int q = 0; q < k; ++q) descend(kids[q], h - 1);
  }

  const ScorePyramid& pyr_;
  const std::vector<std::vector<Eigen::Vector2i>>& cells_;
  const std::vector<double>& yaws_;
  Pose2 center_;
  int n_;
  long max_nodes_;
  int leaf_level_;
  std::vector<ScorePyramid::View> views_;  ///< the pyramid's, for this search
  ScorePyramid::View allowed_view_;        ///< its allowed base (level 0)
  AllowedBlocks allowed_blocks_;           ///< its allowed levels >= 1, on this search's lattice
  int cx_ = 0, cy_ = 0;                    ///< the window centre's local pyramid cell
  int bar_ = 0;
  double ratio_ = 1.0;
  int best_ = 0;
  std::vector<Block> leaves_;
};

/// The scan's points thinned evenly to at most `max_points` (beam order keeps them spread).
std::vector<Eigen::Vector2d> thinned(const std::vector<Eigen::Vector2d>& all, double max_points) {
  std::vector<Eigen::Vector2d> points;
  const std::size_t stride = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::ceil(static_cast<double>(all.size()) / max_points)));
  for (std::size_t k = 0; k < all.size(); k += stride) points.push_back(all[k]);
  return points;
}

/// The yaws of `window`: a step that moves the points at their 90 % range by about one leaf
/// cell (`res`).
std::vector<double> yawTable(const std::vector<Eigen::Vector2d>& points, double res,
                             const RelocalizationWindow& window, const RelocalizerConfig& config) {
  std::vector<double> ranges;
  ranges.reserve(points.size());
  for (const auto& p : points) ranges.push_back(p.norm());
  const std::size_t k90 = ranges.size() * 9 / 10;
  std::nth_element(ranges.begin(), ranges.begin() + k90, ranges.end());
  const double far = std::max(ranges[k90], 1.0);
  double step = std::clamp(res / far, config.min_yaw_step, config.max_yaw_step);
  std::vector<double> yaws;
  if (window.yaw >= M_PI) {
    const int n = static_cast<int>(std::ceil(M_PI / step));
    step = M_PI / n;
    for (int k = -n; k < n; ++k) yaws.push_back(window.center.yaw + k * step);
  } else {
    const int n = static_cast<int>(std::ceil(window.yaw / step));
    for (int k = -n; k <= n; ++k) yaws.push_back(window.center.yaw + k * step);
  }
  return yaws;
}

/// The top-level blocks (every allowed one, at every yaw) scored, in the order (j, i, yaw)
/// (the sort of the roots is not stable: for equal scores this order decides). Two rows of
/// blocks at a time: a 2 x 2 group of blocks with at least three allowed is scored in one pass.
Roots rootsOf(Search& search, int top, int n, int yaws) {
  const int block = 1 << top;
  const int m = (2 * n) / block + 1;  // blocks per side: -n, -n + block, ... <= n
  const auto at = [&](int q) { return -n + q * block; };
  std::vector<char> ok(static_cast<std::size_t>(m) * m);
  std::size_t count = 0;
  for (int r = 0; r < m; ++r)
    for (int q = 0; q < m; ++q) {  // no free space anywhere in the block: not a root
      ok[static_cast<std::size_t>(r) * m + q] = search.allowed(top, at(q), at(r)) ? 1 : 0;
      count += ok[static_cast<std::size_t>(r) * m + q];
    }
  // Reserved (no regrowth: page faults and copies of up to ~10 MB), at the capacity push_back's
  // doubling reaches: an exact capacity, freed, moved glibc's mmap threshold differently and
  // left the campus run's peak RSS 3.4 MiB higher (the heap's peak was the same).
  Roots out;
  out.yaws = yaws;
  if (count * static_cast<std::size_t>(yaws) > std::numeric_limits<std::uint32_t>::max()) {
    search.truncated = true;  // beyond any memory (2^32 roots): no answer rather than a crash
    return out;
  }
  std::vector<Root>& roots = out.roots;
  std::size_t cap = 1;
  while (cap < count * static_cast<std::size_t>(yaws)) cap *= 2;
  roots.reserve(cap);
  out.blocks.reserve(count);
  // Scores of rows r and r + 1: [row - r][q][yaw].
  std::vector<int> sc(2 * static_cast<std::size_t>(m) * yaws);
  const auto cell = [&](int dr, int q, int a) -> int& {
    return sc[(static_cast<std::size_t>(dr) * m + q) * yaws + a];
  };
  const auto isOk = [&](int q, int r) {
    return q < m && r < m && ok[static_cast<std::size_t>(r) * m + q] != 0;
  };
  for (int r = 0; r < m; r += 2) {
    for (int q = 0; q < m; q += 2) {
      const int k = isOk(q, r) + isOk(q + 1, r) + isOk(q, r + 1) + isOk(q + 1, r + 1);
      for (int a = 0; a < yaws && k >= 3; ++a) {
        int sums[4];
        search.score4(top, a, at(q), at(r), block, k, sums);
        for (int g = 0; g < 4; ++g)
          if (isOk(q + g % 2, r + g / 2)) cell(g / 2, q + g % 2, a) = sums[g];
      }
      for (int g = 0; g < 4 && k < 3; ++g)
        if (isOk(q + g % 2, r + g / 2))
          for (int a = 0; a < yaws; ++a)
            cell(g / 2, q + g % 2, a) = search.score(top, a, at(q + g % 2), at(r + g / 2));
    }
    for (int dr = 0; dr < 2 && r + dr < m; ++dr)
      for (int q = 0; q < m; ++q)
        if (isOk(q, r + dr)) {
          const auto number = static_cast<std::uint32_t>(out.blocks.size());
          out.blocks.emplace_back(at(q), at(r + dr));
          for (int a = 0; a < yaws; ++a)
            roots.push_back({cell(dr, q, a), number * static_cast<std::uint32_t>(yaws) +
                                                 static_cast<std::uint32_t>(a)});
        }
  }
  return out;
}

}  // namespace

RelocalizationResult relocalize(const std::vector<Eigen::Vector2d>& all_points,
                                const ScorePyramid& pyr, const RelocalizationWindow& window,
                                const RelocalizerConfig& config) {
  RelocalizationResult out;
  out.pose = window.center;
  if (pyr.empty() || all_points.size() < 3) return out;
  const std::vector<Eigen::Vector2d> points = thinned(all_points, config.max_points);
  const double res = pyr.resolution();
  const int leaf_level = std::min(config.leaf_level, pyr.levels());
  const double leaf = res * (1 << leaf_level);
  out.leaf_size = leaf;
  const std::vector<double> yaws = yawTable(points, leaf, window, config);
  out.yaws = static_cast<int>(yaws.size());
  const int n = static_cast<int>(std::ceil(window.xy / res));

  // Per yaw, the pyramid cell of every point at translation offset 0.
  std::vector<std::vector<Eigen::Vector2i>> cells(yaws.size());
  for (std::size_t a = 0; a < yaws.size(); ++a) {
    const double c = std::cos(yaws[a]), s = std::sin(yaws[a]);
    cells[a].reserve(points.size());
    for (const auto& p : points) {
      const double wx = c * p.x() - s * p.y() + window.center.x;
      const double wy = s * p.x() + c * p.y() + window.center.y;
      cells[a].emplace_back(static_cast<int>(std::floor(wx / res)) - pyr.minX(),
                            static_cast<int>(std::floor(wy / res)) - pyr.minY());
    }
  }
  Search search(pyr, cells, yaws, window.center, n, config.max_nodes, leaf_level);
  // The same comparisons as on the former Block list, so the same order (std::sort's moves
  // follow its comparisons only), ties included.
  Roots roots = rootsOf(search, pyr.levels(), n, static_cast<int>(yaws.size()));
  std::sort(roots.roots.begin(), roots.roots.end(),
            [](const Root& x, const Root& y) { return x.score > y.score; });

  const double full = 255.0 * static_cast<double>(points.size());
  const int bar = static_cast<int>(std::ceil(config.min_score * full));
  search.run(roots, bar, config.ambiguity_ratio);
  out.nodes = search.nodes;
  out.truncated = search.truncated;
  // An unfinished search says nothing: neither the best nor the absence of a rival is known.
  if (search.truncated || search.leaves().empty()) return out;

  // The distinct hypotheses, best first: each farther than ambiguity_xy or turned more than
  // ambiguity_yaw from every better one kept.
  std::vector<Block> leaves = search.leaves();
  std::sort(leaves.begin(), leaves.end(), [](const Block& x, const Block& y) {
    return x.score != y.score
               ? x.score > y.score
               : (x.yaw != y.yaw ? x.yaw < y.yaw : (x.j != y.j ? x.j < y.j : x.i < y.i));
  });
  const int bar2 = std::max(bar, static_cast<int>(std::ceil(config.ambiguity_ratio *
                                                            static_cast<double>(search.best()))));
  for (const Block& b : leaves) {
    if (b.score < bar2 || static_cast<int>(out.candidates.size()) >= config.max_candidates) break;
    const Pose2 p = search.leafPose(b.yaw, b.i, b.j);
    bool distinct = true;
    for (const RelocalizationCandidate& c : out.candidates)
      if (std::hypot(p.x - c.pose.x, p.y - c.pose.y) <= config.ambiguity_xy &&
          std::abs(normalizeAngle(p.yaw - c.pose.yaw)) <= config.ambiguity_yaw) {
        distinct = false;
        break;
      }
    if (distinct) out.candidates.push_back({p, b.score / full});
  }
  out.pose = out.candidates.front().pose;
  out.score = out.candidates.front().score;
  if (out.candidates.size() > 1) {
    out.ambiguous = true;
    out.second_pose = out.candidates[1].pose;
    out.second_score = out.candidates[1].score;
  } else {
    out.found = true;
  }
  return out;
}

}  // namespace sparse_nav::core
