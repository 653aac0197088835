#include "vdb/vdb_io.h"

#include <cctype>
#include <cstdio>
#include <sstream>

#include <openvdb/io/File.h>
#include <openvdb/io/Stream.h>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/input.h"

namespace vdb {
namespace {

// OpenVDB stamps every file with a random UUID (36 characters right after the 21-byte
// header start), so two runs never give the same bytes. Replace it by one derived from a
// hash of the rest of the file: identical grids, identical files, and the UUID still tells
// different contents apart.
void makeUuidDeterministic(std::string& data) {
  constexpr std::size_t kAt = 21, kLen = 36;
  bool looksLikeUuid = data.size() > kAt + kLen;
  for (std::size_t i = 0; looksLikeUuid && i < kLen; ++i) {
    const char c = data[kAt + i];
    looksLikeUuid = (i == 8 || i == 13 || i == 18 || i == 23)
                        ? c == '-'
                        : std::isxdigit(static_cast<unsigned char>(c)) != 0;
  }
  if (!looksLikeUuid) return;
  std::uint64_t h1 = 1469598103934665603ull, h2 = 1099511628211ull;  // two FNV-1a streams
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (i >= kAt && i < kAt + kLen) continue;
    const auto c = static_cast<unsigned char>(data[i]);
    h1 = (h1 ^ c) * 1099511628211ull;
    h2 = (h2 ^ c) * 14029467366897019727ull;
  }
  char uuid[40];
  std::snprintf(uuid, sizeof uuid, "%08x-%04x-4%03x-8%03x-%012llx", unsigned(h1 >> 32),
                unsigned(h1 >> 16 & 0xffff), unsigned(h1 & 0xfff), unsigned(h2 >> 52 & 0xfff),
                static_cast<unsigned long long>(h2 & 0xffffffffffffull));
  data.replace(kAt, kLen, uuid, kLen);
}

}  // namespace

void writeVdb(const std::string& path, const openvdb::GridPtrVec& grids,
              const io::Interrupter* interrupter) {
  openvdb::initialize();
  // Encoded in memory (the file format of io::File, through io::Stream), then written by
  // io::writeFileAtomic: every write checked, synced, renamed into place.
  std::ostringstream os(std::ios::out | std::ios::binary);
  try {
    openvdb::io::Stream stream(os);
    if (openvdb::io::Archive::hasBloscCompression())
      stream.setCompression(openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK);
    stream.write(grids);
  } catch (const std::exception& e) {
    throw io::OutputError(path + ": cannot encode the VDB grids: " + e.what());
  }
  std::string data = os.str();
  makeUuidDeterministic(data);
  io::writeFileAtomic(path, data, interrupter);
}

std::vector<openvdb::FloatGrid::Ptr> readLevelSets(const std::string& path) {
  io::requireRegularFile(path, "VDB");
  openvdb::initialize();
  openvdb::GridPtrVecPtr grids;
  try {
    openvdb::io::File file(path);
    file.open(false);  // no delayed loading: no copy of the file is left in the temp folder
    grids = file.getGrids();
    file.close();
  } catch (const std::exception& e) {
    throw io::InputError(path + ": cannot read the VDB file: " + e.what());
  }
  std::vector<openvdb::FloatGrid::Ptr> out;
  for (const auto& g : *grids) {
    auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
    if (f && f->getGridClass() == openvdb::GRID_LEVEL_SET) out.push_back(f);
  }
  if (out.empty()) throw io::InputError(path + ": holds no float level set grid");
  return out;
}

}  // namespace vdb
