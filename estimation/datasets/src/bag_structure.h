// A walk over a ROS 1 bag's records before librosbag reads it (hand-written: librosbag
// trusts the lengths it reads and allocates what they say, so one corrupted 32-bit
// length asks for gigabytes). Compressed chunks (bz2 through libbz2, lz4 through roslz4,
// as librosbag unpacks them) are unpacked and walked too. Format: the ROS bag 2.0 specification
// (wiki.ros.org/Bags/ Format/2.0): "#ROSBAG V2.0\n", then records of header_len (uint32 LE), a
// header of fields (field_len, "name=value"), data_len (uint32 LE) and data.
#pragma once

#include <string>

namespace strnav::estimation {

/// Throws std::runtime_error "path: cannot read the bag (offset N: what; ...)" when a record's
/// header_len or data_len runs past the end of the file or its chunk, a header field runs past
/// its header, a chunk declares an uncompressed size above 1 GiB or other than what its data
/// holds or unpacks to, its bz2 or lz4 data is corrupt or cut short, its compression is not
/// none, bz2 or lz4, an index entry points where no message of its chunk starts, a chunk info's
/// chunk_pos is not where a chunk starts, or the bag header's index position lies outside the
/// file.
void CheckBagStructure(const std::string& path);

}  // namespace strnav::estimation
