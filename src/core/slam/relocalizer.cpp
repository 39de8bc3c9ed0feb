#include "sparse_nav/core/slam/relocalizer.hpp"

#include <algorithm>
#include <cmath>

namespace sparse_nav::core {

std::string RelocalizerConfig::validate() const {
  if (levels < 0 || levels > 10) return "relocalizer levels must be in [0, 10]";
  if (!(max_points >= 10)) return "relocalizer max_points must be >= 10";
  if (!(min_yaw_step > 1e-4) || !(max_yaw_step >= min_yaw_step) || max_yaw_step > 0.2)
    return "relocalizer yaw steps must satisfy 1e-4 < min <= max <= 0.2 rad";
  if (!(min_score > 0.0 && min_score <= 1.0)) return "relocalizer min_score must be in (0, 1]";
  if (!(ambiguity_ratio > 0.0 && ambiguity_ratio <= 1.0))
    return "relocalizer ambiguity_ratio must be in (0, 1]";
  if (max_nodes < 1) return "relocalizer max_nodes must be >= 1";
  if (!(ambiguity_xy >= 0.0) || !(ambiguity_yaw >= 0.0))
    return "relocalizer ambiguity_xy / ambiguity_yaw must be >= 0";
  return {};
}

ScorePyramid::ScorePyramid(const GrowingGrid<std::uint8_t>& base, int levels)
    : resolution_(base.resolution()) {
  if (base.empty()) return;
  const int pad = 1 << levels;
  min_x_ = base.minX() - pad;
  min_y_ = base.minY() - pad;
  width_ = base.width() + pad;
  height_ = base.height() + pad;
  lo_ = Eigen::Vector2d(base.originX(), base.originY());
  hi_ = lo_ + resolution_ * Eigen::Vector2d(base.width(), base.height());
  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  levels_.assign(static_cast<std::size_t>(levels) + 1, {});
  std::vector<std::uint8_t>& l0 = levels_[0];
  l0.assign(n, 0);
  for (int y = 0; y < base.height(); ++y)
    std::copy(base.data() + static_cast<std::size_t>(y) * base.width(),
              base.data() + static_cast<std::size_t>(y + 1) * base.width(),
              l0.begin() + static_cast<std::size_t>(y + pad) * width_ + pad);
  std::vector<std::uint8_t> tmp(n);
  for (int h = 1; h <= levels; ++h) {
    const int s = 1 << (h - 1);
    const std::vector<std::uint8_t>& prev = levels_[static_cast<std::size_t>(h) - 1];
    // Max over [x, x + 2^h) from two blocks of 2^(h-1): first along x, then along y.
    for (int y = 0; y < height_; ++y) {
      const std::uint8_t* p = prev.data() + static_cast<std::size_t>(y) * width_;
      std::uint8_t* t = tmp.data() + static_cast<std::size_t>(y) * width_;
      for (int x = 0; x < width_; ++x) t[x] = x + s < width_ ? std::max(p[x], p[x + s]) : p[x];
    }
    std::vector<std::uint8_t>& cur = levels_[static_cast<std::size_t>(h)];
    cur.assign(n, 0);
    for (int y = 0; y < height_; ++y) {
      const std::uint8_t* a = tmp.data() + static_cast<std::size_t>(y) * width_;
      std::uint8_t* c = cur.data() + static_cast<std::size_t>(y) * width_;
      if (y + s < height_) {
        const std::uint8_t* b = tmp.data() + static_cast<std::size_t>(y + s) * width_;
        for (int x = 0; x < width_; ++x) c[x] = std::max(a[x], b[x]);
      } else {
        std::copy(a, a + width_, c);
      }
    }
  }
}

std::size_t ScorePyramid::memoryBytes() const {
  std::size_t b = 0;
  for (const auto& l : levels_) b += l.size();
  return b;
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

class Search {
 public:
  Search(const ScorePyramid& pyr, const std::vector<std::vector<Eigen::Vector2i>>& cells,
         const std::vector<double>& yaws, const Pose2& center, int n, long max_nodes)
      : pyr_(pyr), cells_(cells), yaws_(yaws), center_(center), n_(n), max_nodes_(max_nodes) {}

  int score(int h, int yaw, int i, int j) {
    ++nodes;
    int s = 0;
    for (const Eigen::Vector2i& c : cells_[static_cast<std::size_t>(yaw)])
      s += pyr_.at(h, c.x() + i, c.y() + j);
    return s;
  }
  Pose2 leafPose(int yaw, int i, int j) const {
    const double r = pyr_.resolution();
    return Pose2(center_.x + i * r, center_.y + j * r, normalizeAngle(yaws_[yaw]));
  }
  /// Best leaf with score >= `bar`; with `exclude`, leaves near it are skipped.
  bool run(const std::vector<Block>& roots, int bar, const Pose2* exclude, double ex_xy,
           double ex_yaw, Block& best) {
    exclude_ = exclude;
    ex_xy_ = ex_xy;
    ex_yaw_ = ex_yaw;
    best_ = bar - 1;
    found_ = false;
    for (const Block& r : roots) {
      if (r.score <= best_ || truncated) break;  // sorted: no later root can win
      descend(r, pyr_.levels());
    }
    if (truncated) found_ = false;  // not the best: an unfinished search says nothing
    best = found_block_;
    return found_;
  }
  long nodes = 0;
  bool truncated = false;

 private:
  void descend(const Block& b, int h) {
    if (b.score <= best_ || truncated) return;
    if (nodes > max_nodes_) {
      truncated = true;
      return;
    }
    if (h == 0) {
      if (b.i < -n_ || b.i > n_ || b.j < -n_ || b.j > n_) return;
      if (exclude_) {
        const Pose2 p = leafPose(b.yaw, b.i, b.j);
        if (std::hypot(p.x - exclude_->x, p.y - exclude_->y) <= ex_xy_ &&
            std::abs(normalizeAngle(p.yaw - exclude_->yaw)) <= ex_yaw_)
          return;
      }
      best_ = b.score;
      found_block_ = b;
      found_ = true;
      return;
    }
    const int s = 1 << (h - 1);
    Block kids[4];
    int k = 0;
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di) {
        Block c;
        c.yaw = b.yaw;
        c.i = b.i + di * s;
        c.j = b.j + dj * s;
        if (c.i > n_ || c.j > n_) continue;
        c.score = score(h - 1, c.yaw, c.i, c.j);
        kids[k++] = c;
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
  const Pose2* exclude_ = nullptr;
  double ex_xy_ = 0.0, ex_yaw_ = 0.0;
  int best_ = 0;
  bool found_ = false;
  Block found_block_;
};

}  // namespace

RelocalizationResult relocalize(const std::vector<Eigen::Vector2d>& all_points,
                                const ScorePyramid& pyr, const RelocalizationWindow& window,
                                const RelocalizerConfig& config) {
  RelocalizationResult out;
  out.pose = window.center;
  if (pyr.empty() || all_points.size() < 3) return out;
  // Evenly thinned points (beam order keeps them spread over the scan).
  std::vector<Eigen::Vector2d> points;
  const std::size_t stride = static_cast<std::size_t>(
      std::ceil(static_cast<double>(all_points.size()) / config.max_points));
  for (std::size_t k = 0; k < all_points.size(); k += std::max<std::size_t>(1, stride))
    points.push_back(all_points[k]);
  std::vector<double> ranges;
  for (const auto& p : points) ranges.push_back(p.norm());
  const std::size_t k90 = ranges.size() * 9 / 10;
  std::nth_element(ranges.begin(), ranges.begin() + k90, ranges.end());
  const double far = std::max(ranges[k90], 1.0);
  const double res = pyr.resolution();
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
  Search search(pyr, cells, yaws, window.center, n, config.max_nodes);
  const int top = pyr.levels();
  const int block = 1 << top;
  std::vector<Block> roots;
  for (std::size_t a = 0; a < yaws.size(); ++a)
    for (int j = -n; j <= n; j += block)
      for (int i = -n; i <= n; i += block) {
        Block b;
        b.yaw = static_cast<int>(a);
        b.i = i;
        b.j = j;
        b.score = search.score(top, b.yaw, i, j);
        roots.push_back(b);
      }
  std::sort(roots.begin(), roots.end(),
            [](const Block& x, const Block& y) { return x.score > y.score; });

  const double full = 255.0 * static_cast<double>(points.size());
  const int bar = static_cast<int>(std::ceil(config.min_score * full));
  Block best;
  if (search.run(roots, bar, nullptr, 0.0, 0.0, best)) {
    out.pose = search.leafPose(best.yaw, best.i, best.j);
    out.score = best.score / full;
    // Ambiguity: a distinct pose nearly as good?
    const int bar2 =
        std::max(bar, static_cast<int>(std::ceil(config.ambiguity_ratio * best.score)));
    Block second;
    if (search.run(roots, bar2, &out.pose, config.ambiguity_xy, config.ambiguity_yaw, second) ||
        search.truncated) {  // unfinished: a distinct rival cannot be ruled out
      out.second_score = search.truncated ? 0.0 : second.score / full;
      if (!search.truncated) out.second_pose = search.leafPose(second.yaw, second.i, second.j);
      out.ambiguous = true;
    } else {
      out.found = true;
    }
  }
  out.nodes = search.nodes;
  out.truncated = search.truncated;
  return out;
}

}  // namespace sparse_nav::core
