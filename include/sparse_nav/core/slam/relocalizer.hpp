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
// cannot beat the best leaf found so far is cut. The result is the exact best leaf at the base
// resolution (0.1 m, the yaw step); the caller refines and verifies it (Mapper: correlative
// search, ICP, acceptance test, then confirmation by the following scans).
//
// Ambiguity: a second search, excluding leaves near the best, looks for a distinct pose scoring
// at least ambiguity_ratio of the best. A corridor or a symmetric room then gives no answer
// rather than a wrong one.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "sparse_nav/core/common/growing_grid.hpp"
#include "sparse_nav/core/common/pose2.hpp"

namespace sparse_nav::core {

struct RelocalizerConfig {
  int levels = 6;                ///< pyramid heights 0..levels (top block 2^levels base cells)
  double max_points = 160;       ///< scan points used (evenly thinned to this many)
  double min_yaw_step = 0.006;   ///< rad; the step is one base cell at the points' 90 % range
  double max_yaw_step = 0.03;    ///< rad
  double min_score = 0.45;       ///< mean per-point score (0..1) a result must reach
  double ambiguity_ratio = 0.9;  ///< a distinct pose this close to the best: no answer
  double ambiguity_xy = 1.0;     ///< "distinct": farther than this (m) ...
  double ambiguity_yaw = 0.35;   ///< ... or turned more than this (rad)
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

struct RelocalizationResult {
  bool found = false;      ///< a pose reached min_score and passed the ambiguity test
  bool ambiguous = false;  ///< a pose reached min_score, but a distinct one nearly matched it
  Pose2 pose;
  double score = 0.0;         ///< mean per-point score of the best pose (0..1)
  double second_score = 0.0;  ///< best distinct pose's score, 0 when none reached the bar
  Pose2 second_pose;          ///< that pose (when ambiguous and the search finished)
  long nodes = 0;             ///< blocks and leaves scored
  bool truncated = false;     ///< max_nodes was reached
  int yaws = 0;
};

/// The score pyramid over a snapshot of a score grid (the map does not change while the
/// mapper is lost, so one pyramid serves every search of a lost episode).
class ScorePyramid {
 public:
  ScorePyramid() = default;
  ScorePyramid(const GrowingGrid<std::uint8_t>& base, int levels);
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
               : levels_[static_cast<std::size_t>(h)][static_cast<std::size_t>(y) * width_ + x];
  }
  /// World box of the base grid's cells (the map's extent).
  Eigen::Vector2d lo() const { return lo_; }
  Eigen::Vector2d hi() const { return hi_; }
  std::size_t memoryBytes() const;

 private:
  double resolution_ = 0.1;
  int min_x_ = 0, min_y_ = 0, width_ = 0, height_ = 0;
  Eigen::Vector2d lo_ = Eigen::Vector2d::Zero(), hi_ = Eigen::Vector2d::Zero();
  std::vector<std::vector<std::uint8_t>> levels_;
};

/// Best pose of `points` (base frame) within `window` on `pyramid`.
RelocalizationResult relocalize(const std::vector<Eigen::Vector2d>& points,
                                const ScorePyramid& pyramid, const RelocalizationWindow& window,
                                const RelocalizerConfig& config);

/// The window covering the whole map of `pyramid` at every heading.
RelocalizationWindow wholeMapWindow(const ScorePyramid& pyramid);

}  // namespace sparse_nav::core
