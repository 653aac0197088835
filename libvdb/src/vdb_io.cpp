#include "vdb/vdb_io.h"

#include <dlfcn.h>

#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include <openvdb/io/Compression.h>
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

// OpenVDB 10 (Debian 12's) reads a leaf's uncompressed chunk into the leaf's buffer before
// it compares the chunk's size, read from the file, with the buffer's: a .vdb whose chunk
// says 8182 bytes where the leaf has room for 16 overflows the heap (found by fuzz_vdb;
// OpenVDB 11 checks first). The two chunk readers are defined here too, for OpenVDB 10 only:
// a definition in the program takes the place of the shared library's for every caller,
// OpenVDB's own calls included. They check the chunk's header first (an uncompressed size
// equal to the buffer's; for Blosc, a compressed size within the chunk), throwing
// openvdb::RuntimeError as OpenVDB does, then hand the stream back to OpenVDB's function.

// Reads `count` bytes at the stream's position and puts them back (within the stream's
// buffer, else by seeking); false when fewer are left.
bool peek(std::istream& is, char* out, std::streamsize count) {
  std::streambuf* sb = is.rdbuf();
  const std::streamsize got = sb->sgetn(out, count);
  std::streamsize back = 0;
  while (back < got && sb->sungetc() != std::char_traits<char>::eof())
    ++back;
  if (back < got) is.seekg(std::streamoff(back - got), std::ios::cur);
  return got == count;
}

void checkChunk(std::istream& is, const char* data, std::size_t numBytes, bool blosc) {
  if (data == nullptr || !is.good()) return;  // skipped over, not read; or already failed
  char head[24];
  if (!peek(is, head, 8)) return;  // OpenVDB reports the missing size itself
  std::int64_t n = 0;
  std::memcpy(&n, head, 8);
  if (n <= 0) {
    if (n == INT64_MIN || std::uint64_t(-n) != numBytes)
      OPENVDB_THROW(openvdb::RuntimeError, "Expected to read a "
                                               << numBytes << "-byte uncompressed chunk, got a "
                                               << (n == INT64_MIN ? n : -n) << "-byte chunk");
    return;
  }
  if (!blosc) return;
  // Blosc's header (16 bytes): 4 bytes, then the uncompressed, block and compressed sizes,
  // little-endian on every platform. Blosc reads as many bytes as it says, whatever was read.
  std::uint32_t cbytes = 0;
  if (n < 16 || !peek(is, head, 24))
    OPENVDB_THROW(openvdb::RuntimeError, "a " << n << "-byte blosc chunk cut short");
  std::memcpy(&cbytes, head + 8 + 12, 4);
  if (cbytes > std::uint64_t(n))
    OPENVDB_THROW(openvdb::RuntimeError,
                  "a " << n << "-byte blosc chunk whose header says " << cbytes << " bytes");
}

using ChunkReader = void (*)(std::istream&, char*, std::size_t);

#define SKELMORPH_STRING2(x) #x
#define SKELMORPH_STRING(x) SKELMORPH_STRING2(x)

// The shared library's openvdb::io::NAME(std::istream&, char*, size_t), the next definition
// after this program's.
ChunkReader openvdbReader(const std::string& name) {
  const std::string ns = SKELMORPH_STRING(OPENVDB_VERSION_NAME);
  const std::string symbol = "_ZN7openvdb" + std::to_string(ns.size()) + ns + "2io" +
                             std::to_string(name.size()) + name + "ERSiPcm";
  auto* f = reinterpret_cast<ChunkReader>(dlsym(RTLD_NEXT, symbol.c_str()));
  if (!f) OPENVDB_THROW(openvdb::RuntimeError, "cannot find OpenVDB's " << symbol);
  return f;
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
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io::InputError(path + ": cannot open the VDB file: " + std::strerror(errno));
  openvdb::GridPtrVecPtr grids;
  try {
    // Read through io::Stream from a stream that throws at its first failed read: OpenVDB
    // 10's tree readers loop on counts from the file without looking at the stream (an 8 KB
    // file announcing 2^32 root tiles took 15 s; as many children would take all memory),
    // and io::File opens its own stream. No delayed loading: nothing is left in /tmp.
    in.exceptions(std::ios::failbit | std::ios::badbit);
    openvdb::io::Stream stream(in, /*delayLoad=*/false);
    grids = stream.getGrids();
  } catch (const std::ios_base::failure&) {
    throw io::InputError(path + ": cannot read the VDB file: it ends before the data it announces");
  } catch (const std::exception& e) {
    throw io::InputError(path + ": cannot read the VDB file: " + e.what());
  }
  if (!grids) throw io::InputError(path + ": holds no float level set grid");
  std::vector<openvdb::FloatGrid::Ptr> out;
  for (const auto& g : *grids) {
    auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
    if (f && f->getGridClass() == openvdb::GRID_LEVEL_SET) out.push_back(f);
  }
  if (out.empty()) throw io::InputError(path + ": holds no float level set grid");
  return out;
}

}  // namespace vdb

#if OPENVDB_LIBRARY_MAJOR_VERSION_NUMBER == 10
namespace openvdb {
OPENVDB_USE_VERSION_NAMESPACE
namespace OPENVDB_VERSION_NAME {
namespace io {

void bloscFromStream(std::istream& is, char* data, size_t numBytes) {
  static const vdb::ChunkReader original = vdb::openvdbReader("bloscFromStream");
  vdb::checkChunk(is, data, numBytes, true);
  original(is, data, numBytes);
}

void unzipFromStream(std::istream& is, char* data, size_t numBytes) {
  static const vdb::ChunkReader original = vdb::openvdbReader("unzipFromStream");
  vdb::checkChunk(is, data, numBytes, false);
  original(is, data, numBytes);
}

}  // namespace io
}  // namespace OPENVDB_VERSION_NAME
}  // namespace openvdb
#endif
