#pragma once
// Relocalization: where is the robot in the map, when its pose is lost? A multi-resolution,
// branch-and-bound correlative search over translation and yaw, in the spirit of Olson ("Real-time
// correlative scan matching", ICRA 2009, the multi-resolution search) and Hess et al.
// (Cartographer, ICRA 2016, the branch-and-bound "fast correlative scan matcher").
//
// The base grid is the map's coarse match-score grid (NearestPointField::coarseScores). Level h
// of the precomputed pyramid holds, per cell, the maximum of the base over the 2^h x 2^h cells
// starting there, so the sum of level-h values under a rotated scan bounds the score of every
// translation of that 2^h x 2^h block. For every yaw of the window (a step that moves the
// farthest points by about one cell) the blocks are explored best first; a block whose bound
// cannot reach the bar is cut. The caller refines and verifies the result (Mapper: correlative
// search, ICP, acceptance test, the view checks of relocalizer_check.hpp, then confirmation by
// the following scans).
//
// Where the robot may stand: a robot stands where the map saw free space (its own laser clears
// the space around it). The pyramid can carry a second, boolean pyramid of "within free_margin
// of observed free space"; a block without one such cell is never scored. Besides the time this
// saves (most of a building's bounding box is wall, outside or unobserved), it removes the
// look-alike poses inside walls and outside the building.
//
// Ambiguity, in the same pass: the bar of the search is ambiguity_ratio times the best score
// found so far (not the best itself), so every leaf that scores at least ambiguity_ratio of
// the final best is visited. The distinct hypotheses among them (non-maximum suppression:
// farther than ambiguity_xy or turned more than ambiguity_yaw from every better one) are
// returned, best first. More than one: a corridor or a symmetric room, and the caller must
// tell them apart (or give no answer rather than a wrong one).

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/common/tile_view.hpp"
#include "sparse_nav/core/common/tiled_grid.hpp"

namespace sparse_nav::core {

class FreeSpaceGrid;

struct RelocalizerConfig {
  int levels = 6;  ///< pyramid heights 0..levels (top block 2^levels base cells)
  /// The search's answers are the blocks of this level (2^leaf_level base cells wide, scored
  /// by their bound), not single base cells: the verification refines them anyway (a fine
  /// correlative search over +-2 leaf cells, then ICP), and the yaw step follows the leaf
  /// (one leaf cell at the points' 90 % range). 1: 0.2 m leaves on the 0.1 m base, about a
  /// quarter of the work of 0 (single cells) for the same answers (bench/RESULTS.md, kidnap).
  int leaf_level = 1;
  double max_points = 160;       ///< scan points used (evenly thinned to this many)
  double min_yaw_step = 0.006;   ///< rad; the step is one leaf cell at the points' 90 % range
  double max_yaw_step = 0.03;    ///< rad
  double min_score = 0.45;       ///< mean per-point score (0..1) a result must reach
  double ambiguity_ratio = 0.9;  ///< a distinct pose this close to the best: ambiguous
  double ambiguity_xy = 1.0;     ///< "distinct": farther than this (m) ...
  double ambiguity_yaw = 0.35;   ///< ... or turned more than this (rad)
  int max_candidates = 4;        ///< distinct hypotheses returned at most (best first)
  /// Only translations within this distance (m) of space the map observed free are searched
  /// (the robot stands in free space; the margin covers cells its laser never crossed, such as
  /// the ones behind a forward-mounted laser). < 0: everywhere (and for a map without free
  /// space).
  double free_margin = 0.5;
  /// Work bound: a search stops (nothing found) after this many blocks and leaves. A scan that
  /// matches nowhere (unmapped space) is the worst case of branch and bound: the coarse bounds
  /// stay above min_score almost everywhere. ~0.2 us per node at 160 points.
  long max_nodes = 800000;
  std::string validate() const;
};

struct RelocalizationWindow {
  Pose2 center;
  double xy = 3.0;    ///< half-width of the translation window (m)
  double yaw = M_PI;  ///< half-width of the yaw window (rad); >= pi: every heading
};

struct RelocalizationCandidate {
  Pose2 pose;
  double score = 0.0;  ///< mean per-point score (0..1)
  /// Set by the caller's verification (Mapper): the refined pose's fine match score (0..1),
  /// or -1 when the candidate failed (or was not) verified.
  double verified = -1.0;
};

struct RelocalizationResult {
  bool found = false;         ///< a pose reached min_score and no distinct one nearly matched it
  bool ambiguous = false;     ///< a pose reached min_score, but a distinct one nearly matched it
  Pose2 pose;                 ///< the best leaf's centre
  double leaf_size = 0.1;     ///< its edge (m): the translation uncertainty of every answer
  double score = 0.0;         ///< mean per-point score of the best pose (0..1)
  double second_score = 0.0;  ///< best distinct pose's score, 0 when none reached the bar
  Pose2 second_pose;          ///< that pose (when ambiguous and the search finished)
  /// The distinct hypotheses scoring at least ambiguity_ratio of the best, best first (the
  /// best is the first; at most max_candidates). Empty when nothing reached min_score or the
  /// search was truncated.
  std::vector<RelocalizationCandidate> candidates;
  long nodes = 0;          ///< blocks and leaves scored
  bool truncated = false;  ///< max_nodes was reached
  int yaws = 0;
};

/// Of one search (relocalizer.cpp), whether the robot may stand somewhere in each of its
/// level-h blocks, h >= 1: the search's blocks all sit on one lattice (the window's lower
/// corner plus multiples of 2^h), so per level one value per lattice block answers, built for
/// that search from the allowed base over the window only (ScorePyramid::allowedBlocks). Its
/// values are those a pyramid of block maxima over the whole map gives at the lattice's places,
/// at about a third of one base level over the window instead of `levels` whole-map levels.
class AllowedBlocks {
 public:
  /// Whether the level-h block number (u, v) of the lattice holds an allowed cell (h >= 1).
  bool at(int h, int u, int v) const {
    const Level& l = levels_[static_cast<std::size_t>(h)];
    u -= l.u0;
    v -= l.v0;
    return u >= 0 && v >= 0 && u < l.nu && v < l.nv &&
           l.cells[static_cast<std::size_t>(v) * static_cast<std::size_t>(l.nu) +
                   static_cast<std::size_t>(u)] != 0;
  }
  std::size_t memoryBytes() const {
    std::size_t b = 0;
    for (const Level& l : levels_) b += l.cells.capacity();
    return b;
  }

 private:
  friend class ScorePyramid;
  /// The lattice blocks u0 .. u0 + nu - 1 (and v) that meet the pyramid's window, dense.
  struct Level {
    int u0 = 0, v0 = 0, nu = 0, nv = 0;
    std::vector<std::uint8_t> cells;
  };
  std::vector<Level> levels_;  ///< [0] unused (level 0 is the allowed base itself)
};

/// The score pyramid over a snapshot of a score grid (built once per map: the map does not
/// change while the mapper is lost, nor ever in localization mode), and optionally the pyramid
/// of where the robot may stand. Its extent is the base grid's bounding-box view (padded below);
/// its levels are tiled like the base (score_pyramid.cpp): tiles only near the base's tiles.
/// Of the allowed pyramid only level 0 is kept (the search's higher levels: AllowedBlocks).
/// The search reads them through flat tile views (tile_view.hpp: no branch per read), built per
/// search (small: a pointer per tile of the window); the levels' tiles are cleared outside the
/// window, so that a view's read is at()'s everywhere.
class ScorePyramid {
 public:
  using View = FlatTileView<std::uint8_t>;
  ScorePyramid() = default;
  ScorePyramid(const TiledGrid<std::uint8_t>& base, int levels);
  /// With the allowed-translation pyramid: cells within `free_margin` (m) of a cell `free`
  /// observed free (free_margin < 0 or an empty `free`: no such pyramid, everywhere allowed).
  ScorePyramid(const TiledGrid<std::uint8_t>& base, int levels, const FreeSpaceGrid& free,
               double free_margin);
  bool empty() const { return levels_.empty(); }
  int levels() const { return static_cast<int>(levels_.size()) - 1; }
  double resolution() const { return resolution_; }
  /// Global cell of the pyramid's local (0, 0), and its size (the base grid padded below).
  int minX() const { return min_x_; }
  int minY() const { return min_y_; }
  int width() const { return width_; }
  int height() const { return height_; }
  /// Level-h value at local cell (x, y); 0 outside.
  std::uint8_t at(int h, int x, int y) const {
    return (x < 0 || y < 0 || x >= width_ || y >= height_)
               ? 0
               : levels_[static_cast<std::size_t>(h)].atGlobal(x + min_x_, y + min_y_);
  }
  /// Whether some translation in the level-h block at local cell (x, y) is allowed (a block
  /// whose corner is outside the window is not). Level h > 0 scans the block: for tests and
  /// single queries; the search reads allowedBlocks().
  bool allowed(int h, int x, int y) const;
  bool hasAllowed() const { return !allowed_.empty(); }
  /// Level h's tiles (global cells; at() is this inside the window, 0 outside).
  const TiledGrid<std::uint8_t>& level(int h) const { return levels_[static_cast<std::size_t>(h)]; }
  /// Every level by global cell, for hot loops: views()[h].atGlobal(x + minX(), y + minY())
  /// is at(h, x, y) for every x, y. They point into this pyramid's tiles (valid while it lives
  /// unchanged). Of the allowed base (allowedView, level 0): only when hasAllowed().
  std::vector<View> views() const { return index(levels_); }
  View allowedView() const;
  /// For a search whose level-h blocks start at local cells (ox + u 2^h, oy + v 2^h), u, v in
  /// [0, extent / 2^h]: per level 1..levels(), whether each block holds an allowed cell
  /// (AllowedBlocks::at(h, u, v) == allowed(h, ox + u 2^h, oy + v 2^h) for every block whose
  /// corner is inside the window; the caller checks the corner). Empty without hasAllowed().
  AllowedBlocks allowedBlocks(int ox, int oy, int extent) const;
  /// Share of the base cells that are allowed (1 without the allowed pyramid).
  double allowedShare() const;
  /// World box of the base grid's cells (the map's extent).
  Eigen::Vector2d lo() const { return lo_; }
  Eigen::Vector2d hi() const { return hi_; }
  std::size_t memoryBytes() const;

 private:
  using Levels = std::vector<TiledGrid<std::uint8_t>>;
  /// Levels 1..levels of `out` from its level 0: the max over 2^h x 2^h blocks.
  void buildLevels(Levels& out, int levels) const;
  /// Level 0 of the allowed pyramid: the cells whose centre `free` saw free, grown by r cells.
  TiledGrid<std::uint8_t> allowedBase(const FreeSpaceGrid& free, int r) const;
  /// Clears the cells of `levels`' tiles outside the window (no read may see them).
  void clipToWindow(Levels& levels) const;
  /// The views of `levels` over the window.
  std::vector<View> index(const Levels& levels) const;
  bool inWindow(int gx, int gy) const {
    return gx >= min_x_ && gy >= min_y_ && gx < min_x_ + width_ && gy < min_y_ + height_;
  }

  double resolution_ = 0.1;
  int min_x_ = 0, min_y_ = 0, width_ = 0, height_ = 0;
  Eigen::Vector2d lo_ = Eigen::Vector2d::Zero(), hi_ = Eigen::Vector2d::Zero();
  Levels levels_;
  Levels allowed_;  ///< level 0 only; empty: every translation allowed
};

/// Best pose of `points` (base frame) within `window` on `pyramid`, with its distinct rivals.
RelocalizationResult relocalize(const std::vector<Eigen::Vector2d>& points,
                                const ScorePyramid& pyramid, const RelocalizationWindow& window,
                                const RelocalizerConfig& config);

/// The window covering the whole map of `pyramid` at every heading.
RelocalizationWindow wholeMapWindow(const ScorePyramid& pyramid);

}  // namespace sparse_nav::core
