#pragma once
// The batch loop closure of a whole mapping run (batch_loop_closure.hpp), as `sparse_nav_offline
// map` / `simmap` run it after the front end and the Slam nodelet's ~optimize runs it on demand:
// record every scan with the front end's result, then correct the trajectory and rebuild the map
// at the corrected poses.
//
//   core::BatchPass batch;
//   for (each scan) { up = mapper.processPoints(sensors, stamp, odom);
//                     batch.record(sensors, stamp, up, odom, mapper); }
//   const core::OdometryNoiseAlphas noise = mapper.odometryNoise().odometryOnly(...);
//   core::BatchPassResult r = batch.run(mapper.config(), &noise);   // r.map: the corrected map
//
// Memory: every recorded scan is kept (its points, and the subsampled points and normals the
// loop search matches), about 5 kB per 180-beam scan (memoryBytes()).
//
// Copies are cheap (the scans are shared, immutable): the Slam nodelet copies the record under
// its lock and runs the pass outside it while the front end goes on; adopt() then brings the
// scans that came meanwhile into the corrected map.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/common/laser_scan.hpp"
#include "sparse_nav/core/slam/backend/batch_loop_closure.hpp"
#include "sparse_nav/core/slam/mapper.hpp"

namespace sparse_nav::core {

/// One recorded scan as plain data: the input as the front end got it (a LaserScan, or points)
/// and what the loop search needs of it. The map file stores the record this way
/// (io/map_file.hpp), so that a saved map's batch pass can go on in a later session.
struct RecordedScan {
  std::optional<LaserScan> scan;      ///< the input: a LaserScan ...
  std::vector<SensorPoints> sensors;  ///< ... or points, one entry per laser
  double stamp = 0.0;
  /// batch.pose: the record's pose of the scan (the front end's, or an adopted correction).
  BatchScan batch;
};

struct BatchPassResult {
  BatchLoopClosureResult result;
  double ms = 0.0;          ///< loop search and optimisation
  double rebuild_ms = 0.0;  ///< the map rebuilt at the corrected poses
  std::unique_ptr<Mapper> map;
  std::size_t scans = 0;  ///< the recorded scans the pass corrected (the first ones)
};

/// When a scan counts as moved for BatchPass::updateMap: its corrected pose differs from the
/// pose its points were inserted at by more than this. Far below eps_D, and 1 mrad moves a point
/// 12 m away (the free-space rays' length) by 1.2 cm.
struct MapUpdateTolerance {
  double xy = 0.01;    ///< m
  double yaw = 0.001;  ///< rad
  std::string validate() const;
};

/// What BatchPass::updateMap did.
struct MapUpdateStats {
  bool updated = false;        ///< false: refused (Mapper::rewindTo), nothing changed
  bool from_scratch = false;   ///< most scans moved: rebuilt from the first scan (first == 0)
  std::size_t first = 0;       ///< the first scan taken out (== the map's scans: none moved)
  std::size_t scans = 0;       ///< the map's scans after the update
  std::size_t reinserted = 0;  ///< scans taken out and inserted again at their new pose
  std::size_t appended = 0;    ///< scans the map did not have yet, inserted
  std::size_t points_removed = 0, points_before = 0, points_after = 0;
  double ms = 0.0;
};

class BatchPass {
 public:
  explicit BatchPass(const BatchLoopClosureConfig& config = {}) : config_(config) {}

  /// After mapper.processScan(scan, odometry) returned `update`.
  void record(const LaserScan& scan, const ScanUpdate& update, const std::optional<Pose2>& odometry,
              const Mapper& mapper);
  /// After mapper.processPoints(sensors, stamp, odometry) returned `update`.
  void record(const std::vector<SensorPoints>& sensors, double stamp, const ScanUpdate& update,
              const std::optional<Pose2>& odometry, const Mapper& mapper);
  std::size_t size() const { return entries_.size(); }
  /// The stamp of recorded scan k (k < size()).
  double stamp(std::size_t k) const { return entries_[k]->stamp; }
  /// The record as plain data, each scan with its current pose (a deep copy: call it outside
  /// any lock that scans wait for; copy the BatchPass under the lock instead, which is cheap).
  std::vector<RecordedScan> recordedScans() const;
  /// Recorded scan k (k < size()), its points and normals derived from its scan (see
  /// record()); its batch.pose is the one recorded, not its pose now (that is poses()[k]).
  RecordedScan recordedScan(std::size_t k) const;
  /// Appends scans recorded elsewhere (a saved map's, in run order) to the record. Their
  /// batch.pose is their pose; a later run() corrects them together with the scans recorded
  /// after them.
  void restore(std::vector<RecordedScan> scans);
  /// The next recorded scan starts a new odometry (a new session on a saved map): no odometry
  /// edge links it to the scan before (BatchScan::odometry_restart).
  void restartOdometry() { restart_odometry_ = true; }
  bool empty() const { return entries_.empty(); }
  void clear();
  std::size_t memoryBytes() const;

  /// Corrects the first `count` recorded scans (all by default) and rebuilds their map with
  /// `config` (the front end's). `noise`: the front end's odometry noise estimate for the
  /// odometry edges (else the batch config's).
  BatchPassResult run(const MapperConfig& config, const OdometryNoiseAlphas* noise = nullptr,
                      std::optional<std::size_t> count = std::nullopt) const;
  /// run()'s first half: the loop closure's corrected poses (result), no map (map null,
  /// rebuild_ms 0). run() is closeLoops() and then rebuild() at its poses; a caller may free
  /// memory in between (the offline tool returns the loop closure's freed heap to the system
  /// before the rebuild, so that the rebuilt map does not sit on top of it).
  BatchPassResult closeLoops(const OdometryNoiseAlphas* noise = nullptr,
                             std::optional<std::size_t> count = std::nullopt) const;

  /// The map of the first poses.size() recorded scans rebuilt at `poses` (as run() rebuilds it
  /// at the batch pass's), e.g. at the online back end's correction; result.result.poses =
  /// `poses`, so adopt() takes it as it takes run()'s.
  BatchPassResult rebuild(const MapperConfig& config, std::vector<Pose2> poses) const;
  /// The map `map` of this record's first map.trajectory().size() scans (map scan k = recorded
  /// scan k: a rebuild(), or a front end that recorded every scan since its reset) brought to
  /// `poses` (one per scan, at least as many as the map has) without rebuilding the world: the
  /// scans from the first whose pose in the map differs from `poses` by more than `tolerance`
  /// are taken out (Mapper::rewindTo) and inserted again at `poses` with the eps_D rule, in
  /// order, then the scans the map did not have yet are added. The result is rebuild(config,
  /// poses)'s map but for the unmoved scans before the first moved one, which keep their points
  /// where they are (within the tolerance). A correction moves every scan after its loop's
  /// older end, so that is where the work starts; when that leaves fewer than a quarter of the
  /// map's scans in place, taking the rest out point by point costs more than starting over, and
  /// the map is rebuilt from scratch at `poses` (stats.from_scratch; the result is rebuild()'s).
  /// Refused (stats.updated false) when rewindTo refuses or the poses do not cover the map:
  /// rebuild() is then the tool.
  MapUpdateStats updateMap(Mapper& map, const std::vector<Pose2>& poses,
                           const MapUpdateTolerance& tolerance = {}) const;
  /// updateMap(map, poses for the first poses.size() scans, the rest moved by the last one's
  /// correction as adopt() moves them), then as adopt(): the record's poses become those, and
  /// `map` tracks on from its pose moved likewise. In place: the front end's own map, under the
  /// lock that guards it. Returns the correction, or nothing when updateMap refused.
  std::optional<Pose2> adoptInPlace(Mapper& map, const std::vector<Pose2>& poses,
                                    const MapUpdateTolerance& tolerance = {},
                                    MapUpdateStats* stats = nullptr);
  /// Recorded scan k as the loop closure takes it, at its pose now (front end's, or adopted).
  BatchScan scan(std::size_t k) const;
  /// Per recorded scan: the front end's pose, or the adopted correction.
  const std::vector<Pose2>& poses() const { return poses_; }

  /// Brings result (a run() or rebuild() of this record's first result.scans scans) up to the
  /// first `count` recorded scans, as adopt() would: each inserted into result.map, moved by
  /// the correction of the last corrected scan. Reads only; so a copy of the record can do it
  /// outside the lock that guards the original, and adopt() on the original then has only the
  /// scans recorded after the copy left to insert.
  void catchUp(BatchPassResult& result, std::size_t count) const;

  /// After run() on the first result.scans scans while `front` (the mapper those scans were
  /// recorded from) went on: the scans recorded since are inserted into result.map, moved by the
  /// correction of the last corrected scan (as the front end had them placed relative to it);
  /// result.map then tracks on from `front`'s pose, moved likewise, with `front`'s odometry
  /// noise estimate and the last recorded odometry; the record's poses become the corrected
  /// ones, so a later run starts from them. Returns that correction (new pose = correction *
  /// old pose).
  Pose2 adopt(BatchPassResult& result, const Mapper& front);

 private:
  /// Immutable once recorded (shared between copies); its pose lives in poses_ (adopt rewrites
  /// it), not in batch.pose.
  using Entry = RecordedScan;
  void add(Entry entry, const ScanUpdate& update, const std::optional<Pose2>& odometry,
           const Mapper& mapper, const std::vector<ScanPoints>& parts);
  /// The kept (ICP-subsampled) points of `parts` and their normals, appended to b.
  static void keptPoints(const std::vector<ScanPoints>& parts, double normal_radius,
                         double icp_subsample, BatchScan& b);
  /// Inserts entry k into `mapper` at `pose` (only recorded when the front end rejected it).
  static void insert(const Entry& e, const Pose2& pose, Mapper& mapper);
  /// Entry k's points as `mapper` filters them on insertion (Mapper::rewindTo's source).
  static std::vector<ScanPoints> parts(const Entry& e, const Mapper& mapper);

  BatchLoopClosureConfig config_;
  std::vector<std::shared_ptr<const Entry>> entries_;
  std::vector<Pose2> poses_;  ///< per entry: the front end's estimate (or an adopted correction)
  /// How a recorded LaserScan's batch points are made (the recording mapper's settings).
  struct Derivation {
    ScanPointsConfig scan;
    double normal_radius = 0.0;
    double icp_subsample = 0.0;
  };
  /// Per entry: set when its batch points and normals are derived from its scan, not stored.
  std::vector<std::optional<Derivation>> derive_;
  bool restart_odometry_ = false;  ///< the next recorded scan gets odometry_restart
};

}  // namespace sparse_nav::core
