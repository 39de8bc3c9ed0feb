#pragma once
// The map file's graph section (version 2, io/map_file.hpp): the robot's pose when saved, the
// record of scans and the loop edges. Internal to the io library.

#include <cstddef>
#include <string>

#include "map_file_bytes.hpp"
#include "sparse_nav/io/map_file.hpp"

namespace sparse_nav::io {

/// Encoded size of the section, for the writer's reservation.
std::size_t graphBytes(const MapFileView& view);
/// Writes the section; checks each scan (std::invalid_argument) before writing it, and the
/// robot pose, the scan count and the loops before anything.
void writeGraph(map_file_detail::ByteWriter& out, const MapFileView& view);
/// Reads the section into `file` (counts checked against the bytes left before allocating).
void readGraph(map_file_detail::ByteReader& in, MapFile& file);
/// The first reason the section's content is invalid (non-finite values, mismatched sizes,
/// loops out of range), or "" if it is valid.
std::string graphProblem(const MapFile& file);

}  // namespace sparse_nav::io
