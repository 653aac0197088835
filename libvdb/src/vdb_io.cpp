#include "skelmorph/vdb/vdb_io.h"

#include <dlfcn.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <ostream>
#include <set>
#include <stdexcept>
#include <streambuf>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <openvdb/io/Archive.h>
#include <openvdb/io/Compression.h>
#include <openvdb/io/DelayedLoadMetadata.h>
#include <openvdb/io/GridDescriptor.h>
#include <openvdb/io/io.h>

#define XXH_INLINE_ALL  // Debian's libxxhash-dev, header only: no library to link or export
#include <xxhash.h>

#include "skelmorph/io/atomic_file.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/input.h"
#include "skelmorph/io/text.h"
#include "vdb_io_counters.h"

namespace skelmorph::vdb {
namespace {

// OpenVDB stamps every file with a random UUID (36 characters right after the 21-byte
// header start), so two runs never give the same bytes. skelmorph replaces it by one derived
// from a hash of the rest of the file: identical grids, identical files, and the UUID still
// tells different contents apart. The encoder's bytes go straight to the atomic file through
// this buffer, hashed on the way (XXH3's 128 bits over every byte but the UUID's: FNV-1a
// byte by byte, as it was, took 11 ms of `convolve`'s serial writer for a 10 MB file); the
// UUID is written over OpenVDB's at the end, before the file is committed. No image of the
// file in memory (a string grown by doubling, then copied: 7 % of `convolve`'s samples).
class HashingFileBuf : public std::streambuf {
 public:
  explicit HashingFileBuf(io::AtomicFile& file)
      : file_(file), buffer_(kBytes), state_(XXH3_createState()) {
    if (!state_ || XXH3_128bits_reset(state_.get()) != XXH_OK) throw std::bad_alloc();
    setp(buffer_.data(), buffer_.data() + buffer_.size());
  }
  /// Sends what is buffered to the file; then writes the UUID of the hash over OpenVDB's.
  void finish() {
    drain();
    if (offset_ <= kAt + kLen || !looksLikeUuid()) return;  // not a file OpenVDB stamped
    const XXH128_hash_t h = XXH3_128bits_digest(state_.get());
    const std::uint64_t h1 = h.high64, h2 = h.low64;
    char uuid[40];
    std::snprintf(uuid, sizeof uuid, "%08x-%04x-4%03x-8%03x-%012llx", unsigned(h1 >> 32),
                  unsigned(h1 >> 16 & 0xffff), unsigned(h1 & 0xfff), unsigned(h2 >> 52 & 0xfff),
                  static_cast<unsigned long long>(h2 & 0xffffffffffffull));
    file_.overwrite(kAt, uuid, kLen);
  }

 protected:
  int_type overflow(int_type c) override {
    drain();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override {
    drain();
    return 0;
  }

 private:
  static constexpr std::size_t kAt = 21, kLen = 36, kBytes = std::size_t(1) << 20;

  void drain() {
    const char* p = pbase();
    const std::size_t n = static_cast<std::size_t>(pptr() - pbase());
    // The UUID's bytes among these, [lo, hi): kept aside, not hashed.
    const std::size_t lo = std::clamp(kAt, offset_, offset_ + n) - offset_;
    const std::size_t hi = std::clamp(kAt + kLen, offset_, offset_ + n) - offset_;
    if (lo < hi) std::copy(p + lo, p + hi, uuid_ + (offset_ + lo - kAt));
    hash(p, p + lo);
    hash(p + hi, p + n);
    file_.write(p, n);
    offset_ += n;
    setp(buffer_.data(), buffer_.data() + buffer_.size());
  }
  void hash(const char* from, const char* to) {
    if (from < to) XXH3_128bits_update(state_.get(), from, static_cast<std::size_t>(to - from));
  }
  bool looksLikeUuid() const {
    for (std::size_t i = 0; i < kLen; ++i) {
      const char c = uuid_[i];
      if (!((i == 8 || i == 13 || i == 18 || i == 23)
                ? c == '-'
                : std::isxdigit(static_cast<unsigned char>(c)) != 0))
        return false;
    }
    return true;
  }

  io::AtomicFile& file_;
  std::vector<char> buffer_;
  std::size_t offset_ = 0;
  char uuid_[kLen] = {};
  struct FreeState {
    void operator()(XXH3_state_t* s) const { XXH3_freeState(s); }
  };
  std::unique_ptr<XXH3_state_t, FreeState> state_;
};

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

// Reads the float grids of a .vdb file and steps over the others, where io::Stream reads
// every grid: a point grid's attribute arrays are read by code that trusts the file (a
// corrupt page size fails an assertion in PagedInputStream, a corrupt Blosc header crashes
// libblosc; found by fuzz_vdb), and skelmorph renders level sets only. The archive is
// walked as io::Stream walks it (header, metadata, grid count, then each grid's descriptor
// and data); a grid of another type is stepped over to the end its descriptor records
// (files written by io::File, as Houdini's and Blender's are), or, in a file without those
// offsets (written by io::Stream), read and dropped when it is one of OpenVDB's plain tree
// types. A point grid in such a file is refused by name: it cannot be stepped over.
class FloatGridReader : public openvdb::io::Archive {
 public:
  std::vector<openvdb::FloatGrid::Ptr> read(std::istream& is, std::uint64_t bytes) {
    readHeader(is);
    openvdb::io::StreamMetadata::Ptr streamMetadata(new openvdb::io::StreamMetadata);
    openvdb::io::setStreamMetadataPtr(is, streamMetadata, /*transfer=*/false);
    openvdb::io::setVersion(is, libraryVersion(), fileVersion());
    openvdb::io::setDataCompression(is, compression());
    openvdb::MetaMap meta;
    meta.readMeta(is);
    const std::int32_t count = readGridCount(is);
    std::vector<openvdb::FloatGrid::Ptr> grids;
    std::vector<openvdb::io::GridDescriptor> descriptors;
    NamedGridMap named;
    for (std::int32_t i = 0; i < count; ++i) {
      const std::streamoff start = is.tellg();
      const Descriptor d = peekDescriptor(is, bytes);
      const bool wanted = d.type == openvdb::FloatGrid::gridType();
      if (!wanted && d.end > is.tellg() && std::uint64_t(d.end) <= bytes) {
        is.seekg(d.end);
        continue;
      }
      if (!wanted && !isPlainTree(d.type))
        OPENVDB_THROW(openvdb::IoError,
                      "grid \"" << openvdb::io::GridDescriptor::nameAsString(d.name)
                                << "\" is of type " << d.type
                                << ", which skelmorph does not read, and the file does not "
                                   "record where it ends");
      is.seekg(start);
      openvdb::io::GridDescriptor gd;
      openvdb::GridBase::Ptr grid = gd.read(is);
      readGrid(grid, gd, is);
      if (!wanted) continue;
      grids.push_back(openvdb::gridPtrCast<openvdb::FloatGrid>(grid));
      descriptors.push_back(gd);
      named[gd.uniqueName()] = grid;
    }
    for (const openvdb::io::GridDescriptor& gd : descriptors)
      connectInstance(gd, named);
    return grids;
  }

 private:
  struct Descriptor {
    std::string name, type;
    std::streamoff end = 0;  // where the grid's data ends, 0 when not recorded
  };

  // A length-prefixed string, refused when it is longer than what is left of the file.
  static std::string readString(std::istream& is, std::uint64_t bytes) {
    std::uint32_t n = 0;
    is.read(reinterpret_cast<char*>(&n), sizeof n);
    if (n > bytes - std::min<std::uint64_t>(bytes, std::uint64_t(is.tellg())))
      OPENVDB_THROW(openvdb::IoError, "a " << n << "-byte name runs past the end of the file");
    std::string s(n, '\0');
    if (n > 0) is.read(&s[0], n);
    return s;
  }

  // GridDescriptor::read's fields, read without creating a grid of the type: name, type
  // (without the half-float suffix), instance parent, then three offsets.
  Descriptor peekDescriptor(std::istream& is, std::uint64_t bytes) const {
    Descriptor d;
    d.name = readString(is, bytes);
    d.type = readString(is, bytes);
    const std::string half = "_HalfFloat";
    if (d.type.size() > half.size() &&
        d.type.compare(d.type.size() - half.size(), half.size(), half) == 0)
      d.type.resize(d.type.size() - half.size());
    if (fileVersion() >= openvdb::OPENVDB_FILE_VERSION_GRID_INSTANCING) readString(is, bytes);
    std::int64_t offsets[3] = {0, 0, 0};
    is.read(reinterpret_cast<char*>(offsets), sizeof offsets);
    d.end = offsets[2];
    return d;
  }

  // OpenVDB's plain tree types (their buffers go through the chunk readers checked below).
  static bool isPlainTree(const std::string& type) {
    for (const std::string& t : {openvdb::DoubleGrid::gridType(), openvdb::Int32Grid::gridType(),
                                 openvdb::Int64Grid::gridType(), openvdb::BoolGrid::gridType(),
                                 openvdb::MaskGrid::gridType(), openvdb::Vec3IGrid::gridType(),
                                 openvdb::Vec3SGrid::gridType(), openvdb::Vec3DGrid::gridType()})
      if (type == t) return true;
    return false;
  }
};

// A string a stream appends to (a chunk of encoded leaves), its size the stream's position.
class AppendBuf : public std::streambuf {
 public:
  std::string bytes;

 protected:
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    bytes.append(s, static_cast<std::size_t>(n));
    return n;
  }
  int_type overflow(int_type c) override {
    if (!traits_type::eq_int_type(c, traits_type::eof()))
      bytes.push_back(traits_type::to_char_type(c));
    return traits_type::not_eof(c);
  }
};

// A grid's leaf buffers, encoded for the file before its record is written: each leaf's value mask
// and compressed values, as LeafNode::writeBuffers writes them, in chunks of 64 leaves in the
// tree's order (depth first, the order the tree writes them and LeafManager numbers them); and, per
// leaf, what the grid's "file_delayed_load" metadata records: the leaf's mask-compression byte and
// the size of its compressed values chunk (8-byte count included), read off the leaf's own bytes.
struct EncodedLeaves {
  std::vector<std::string> chunks;
  std::vector<std::int8_t> masks;
  std::vector<std::int64_t> sizes;
};

// The mask-compression byte and the values chunk's size of one leaf's encoding `[at, end)`
// (writeCompressedValues' layout: the value mask, the byte, the inactive values it names, the
// selection mask when it names two, then the chunk: its int64 count, then that many bytes, or minus
// that many uncompressed ones). False when the bytes do not read so.
template <class LeafT>
bool readLeafLayout(const std::string& b, std::size_t at, std::size_t end, std::int8_t& mask,
                    std::int64_t& size) {
  namespace vio = openvdb::io;
  const std::size_t maskBytes = LeafT::NodeMaskType::memUsage();
  if (end < at + maskBytes + 1) return false;
  mask = static_cast<std::int8_t>(b[at + maskBytes]);
  std::size_t inactive = 0;
  bool selection = false;
  switch (mask) {
    case vio::NO_MASK_OR_INACTIVE_VALS:
    case vio::NO_MASK_AND_MINUS_BG:
    case vio::NO_MASK_AND_ALL_VALS:
      break;
    case vio::NO_MASK_AND_ONE_INACTIVE_VAL:
      inactive = 1;
      break;
    case vio::MASK_AND_NO_INACTIVE_VALS:
      selection = true;
      break;
    case vio::MASK_AND_ONE_INACTIVE_VAL:
      inactive = 1, selection = true;
      break;
    case vio::MASK_AND_TWO_INACTIVE_VALS:
      inactive = 2, selection = true;
      break;
    default:
      return false;
  }
  const std::size_t chunk = at + maskBytes + 1 + inactive * sizeof(typename LeafT::ValueType) +
                            (selection ? maskBytes : 0);
  std::int64_t count = 0;
  if (end < chunk + sizeof count) return false;
  std::memcpy(&count, b.data() + chunk, sizeof count);
  size = static_cast<std::int64_t>(end - chunk);
  return count != INT64_MIN && std::uint64_t(count < 0 ? -count : count) + 8 == std::uint64_t(size);
}

// Encodes the leaves of `grid` in parallel with the stream's compression `flags` (as
// LeafNode::writeBuffers does, each chunk on a stream of its own), polling `interrupter` every
// chunk. The grid's compressed bytes are held until they are written (about the grid's share
// of the file; the grid itself takes several times that). A task context of its own: a
// cancelled caller (another frame of a run failing) must not end it early and leave leaves out;
// isolated: a waiting thread runs only this grid's chunks.
template <class GridT>
EncodedLeaves encodeLeaves(const GridT& grid, std::uint32_t flags,
                           const io::Interrupter* interrupter) {
  using LeafT = typename GridT::TreeType::LeafNodeType;
  std::vector<const LeafT*> leaves;
  leaves.reserve(grid.tree().leafCount());
  for (auto it = grid.tree().cbeginLeaf(); it; ++it)
    leaves.push_back(it.getLeaf());
  constexpr std::size_t kLeaves = 64;
  EncodedLeaves out;
  out.chunks.resize((leaves.size() + kLeaves - 1) / kLeaves);
  out.masks.resize(leaves.size());
  out.sizes.resize(leaves.size());
  const void* background = &grid.tree().background();
  const bool toHalf = grid.saveFloatAsHalf();
  std::atomic<bool> readable{true}, stopped{false};
  auto encode = [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t c = r.begin(); c < r.end(); ++c) {
      if (stopped || (interrupter && interrupter->stopRequested())) {
        stopped = true;  // io::Interrupted below
        return;
      }
      AppendBuf buffer;
      std::ostream os(&buffer);
      os.exceptions(std::ios::badbit);
      openvdb::io::setDataCompression(os, flags);
      openvdb::io::setGridBackgroundValuePtr(os, background);
      for (std::size_t i = c * kLeaves, end = std::min(leaves.size(), i + kLeaves); i < end; ++i) {
        const std::size_t at = buffer.bytes.size();
        leaves[i]->writeBuffers(os, toHalf);
        if (!readLeafLayout<LeafT>(buffer.bytes, at, buffer.bytes.size(), out.masks[i],
                                   out.sizes[i]))
          readable = false;
      }
      out.chunks[c] = std::move(buffer.bytes);
    }
  };
  tbb::task_group_context own(tbb::task_group_context::isolated);
  tbb::this_task_arena::isolate([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, out.chunks.size()), encode, own);
  });
  if (stopped) throw io::Interrupted(interrupter->signal());
  if (!readable)
    throw std::runtime_error("a leaf's encoding does not read as OpenVDB 10 lays it out");
  return out;
}

// io::Stream's encoder (Archive::write and writeGrid of OpenVDB 10, the file format of io::File
// without grid offsets), but each leaf compressed once: OpenVDB's writeGrid fills the delayed-load
// metadata by compressing every leaf to learn its size, then compresses them all again for the
// file, one after another (a fifth of `convolve`'s time at h 0.002, docs/performance.md). Here the
// leaves are encoded first, in parallel, the metadata taken from their bytes, and the bytes written
// after the grid's topology. The same bytes as OpenVDB's, field by field (the test compares them
// with io::Stream's): the header, the file's empty metadata, the grid count, then per grid its
// descriptor, compression, metadata (the delayed-load record and the statistics OpenVDB adds),
// transform, topology and leaves. Only where every grid is skelmorph's kind: float or Vec3s values,
// full floats, Blosc with active-mask compression (the flags the delayed-load sizes assume), no
// tree shared between grids (an instance); anything else is written by OpenVDB's own
// Archive::write.
std::atomic<std::size_t> gGridsEncodedHere{0};

class GridWriter : public openvdb::io::Archive {
 public:
  explicit GridWriter(const io::Interrupter* interrupter) : interrupter_(interrupter) {}

  void writeArchive(std::ostream& os, const openvdb::GridCPtrVec& grids) const {
    namespace vio = openvdb::io;
    // A stream that has stream metadata already (not writeVdb's) is left to OpenVDB: the
    // stream keeps the address of the shared pointer it was given, which cannot be restored.
    if (!ownEncoding(grids) || vio::getStreamMetadataPtr(os))
      return Archive::write(os, grids, /*seekable=*/false);
    vio::StreamMetadata::Ptr file(new vio::StreamMetadata);
    vio::setStreamMetadataPtr(os, file, /*transfer=*/false);
    struct Clear {  // however the writing ends: `file` ends with this function
      std::ostream& os;
      ~Clear() { vio::clearStreamMetadataPtr(os); }
    } clear{os};
    vio::setDataCompression(os, compression());
    vio::setWriteGridStatsMetadata(os, isGridStatsMetadataEnabled());
    writeHeader(os, /*seekable=*/false);
    openvdb::MetaMap().writeMeta(os);
    const std::int32_t count = static_cast<std::int32_t>(grids.size());
    os.write(reinterpret_cast<const char*>(&count), sizeof count);
    // Unique names as Archive::write gives them: a suffix on a repeated or empty name.
    std::map<std::string, int> uses;
    for (const openvdb::GridBase::ConstPtr& g : grids)
      ++uses[g->getName()];
    std::set<std::string> taken;
    for (const openvdb::GridBase::ConstPtr& g : grids) {
      std::string name = g->getName();
      if (name.empty() || uses[name] > 1) name = vio::GridDescriptor::addSuffix(name, 0);
      for (int n = 1; taken.count(name) != 0; ++n)
        name = vio::GridDescriptor::addSuffix(g->getName(), n);
      taken.insert(name);
      vio::GridDescriptor gd(name, g->type(), g->saveFloatAsHalf());
      writeRecord(gd, *g, file, os);
      vio::setDataCompression(os, compression());
    }
  }

 private:
  bool ownEncoding(const openvdb::GridCPtrVec& grids) const {
    if (compression() != (openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK))
      return false;
    std::set<const openvdb::TreeBase*> trees;
    for (const openvdb::GridBase::ConstPtr& g : grids) {
      if (!g || g->saveFloatAsHalf() || !trees.insert(&g->baseTree()).second) return false;
      if (!g->isType<openvdb::FloatGrid>() && !g->isType<openvdb::Vec3SGrid>()) return false;
    }
    return true;
  }

  void writeRecord(openvdb::io::GridDescriptor& gd, const openvdb::GridBase& grid,
                   openvdb::io::StreamMetadata::Ptr& file, std::ostream& os) const {
    namespace vio = openvdb::io;
    // The grid's stream metadata while it is written, the file's restored after. (The stream keeps
    // the address of the shared pointer it is given, not a copy.)
    struct Restore {
      std::ostream& os;
      vio::StreamMetadata::Ptr& file;
      ~Restore() { vio::setStreamMetadataPtr(os, file, /*transfer=*/false); }
    } restore{os, file};
    vio::StreamMetadata::Ptr meta(new vio::StreamMetadata(*file));
    meta->setHalfFloat(grid.saveFloatAsHalf());
    meta->gridMetadata() = static_cast<const openvdb::MetaMap&>(grid);
    vio::setStreamMetadataPtr(os, meta, /*transfer=*/false);
    gd.writeHeader(os);
    gd.writeStreamPos(os);  // zeros: a stream records no offsets
    setGridCompression(os, grid);
    const std::uint32_t flags = vio::getDataCompression(os);
    const EncodedLeaves leaves =
        grid.isType<openvdb::FloatGrid>()
            ? encodeLeaves(static_cast<const openvdb::FloatGrid&>(grid), flags, interrupter_)
            : encodeLeaves(static_cast<const openvdb::Vec3SGrid&>(grid), flags, interrupter_);
    const openvdb::GridBase::ConstPtr copy = grid.copyGrid();  // shares the tree
    const openvdb::GridBase::Ptr record = openvdb::ConstPtrCast<openvdb::GridBase>(copy);
    record->insertMeta(openvdb::GridBase::META_FILE_DELAYED_LOAD, vio::DelayedLoadMetadata());
    if (!leaves.masks.empty()) {
      auto delayed =
          record->getMetadata<vio::DelayedLoadMetadata>(openvdb::GridBase::META_FILE_DELAYED_LOAD);
      delayed->resizeMask(leaves.masks.size());
      delayed->resizeCompressedSize(leaves.sizes.size());
      for (std::size_t i = 0; i < leaves.masks.size(); ++i) {
        delayed->setMask(i, leaves.masks[i]);
        delayed->setCompressedSize(i, leaves.sizes[i]);
      }
    }
    if (vio::getWriteGridStatsMetadata(os)) {
      record->addStatsMetadata();
      record->insertMeta(openvdb::GridBase::META_FILE_COMPRESSION,
                         openvdb::StringMetadata(vio::compressionToString(flags)));
    }
    record->writeMeta(os);
    grid.writeTransform(os);
    grid.writeTopology(os);
    for (const std::string& chunk : leaves.chunks)
      os.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    ++gGridsEncodedHere;
  }

  const io::Interrupter* interrupter_;
};

}  // namespace

void writeVdb(const std::string& path, const openvdb::GridPtrVec& grids,
              const io::Interrupter* interrupter, morph::UpAxis up) {
  if (up != morph::UpAxis::Z) {
    openvdb::GridPtrVec turned;
    for (const openvdb::GridBase::Ptr& g : grids)
      turned.push_back(withUpAxis(g, up));
    return writeVdb(path, turned, interrupter, morph::UpAxis::Z);
  }
  openvdb::initialize();
  // Encoded as io::Stream encodes (the file format of io::File) straight into an io::AtomicFile:
  // every write checked, the UUID made from the content, synced, renamed into place.
  io::AtomicFile file(path, interrupter);
  HashingFileBuf buffer(file);
  std::ostream os(&buffer);
  os.exceptions(std::ios::badbit);  // a failed write (OutputError) ends the encoding
  try {
    GridWriter writer(interrupter);
    if (openvdb::io::Archive::hasBloscCompression())
      writer.setCompression(openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK);
    writer.writeArchive(os, openvdb::GridCPtrVec(grids.begin(), grids.end()));
    buffer.finish();
  } catch (const io::Error&) {  // the file's own (OutputError, Interrupted): as they are
    throw;
  } catch (const std::exception& e) {
    throw io::OutputError(path + ": cannot encode the VDB grids: " + e.what());
  }
  file.commit();
}

void writeConvolution(const std::string& path, const ConvolutionGrids& grids,
                      const std::vector<MovingCurve>& motion, VelocityOptions velocity,
                      morph::UpAxis up, const io::Interrupter* interrupter) {
  velocity.up = up;
  const openvdb::GridBase::Ptr v = velocityGrid(*grids.density, motion, velocity);
  writeVdb(path, {grids.surface, grids.density, v}, interrupter, up);
}

std::vector<openvdb::FloatGrid::Ptr> readLevelSets(const std::string& path) {
  io::requireRegularFile(path, "VDB");
  openvdb::initialize();
  // Every grid OpenVDB writes carries "file_delayed_load" metadata (per-leaf masks and sizes,
  // Blosc-compressed), whose reader hands libblosc a buffer without checking it against the
  // header Blosc reads: a 16-byte buffer whose header announces 16 MB segfaults (found by
  // fuzz_vdb). skelmorph loads whole grids and has no use for it: unregistered, the type is
  // read as unknown metadata, its bytes as the file sizes them, and dropped, as OpenVDB drops
  // every "__" type it does not know. Writing is unaffected (writeVdb's files keep it).
  static const bool unregistered =
      (openvdb::Metadata::unregisterType(openvdb::io::DelayedLoadMetadata::staticTypeName()), true);
  (void)unregistered;
  io::InputFile file(path, "VDB");  // a regular file, or refused before it is opened
  std::istream& in = file.stream();
  const auto bytes = static_cast<std::uint64_t>(file.size());
  std::vector<openvdb::FloatGrid::Ptr> grids;
  try {
    // Read from a stream that throws at its first failed read: OpenVDB 10's tree readers
    // loop on counts from the file without looking at the stream (an 8 KB file announcing
    // 2^32 root tiles took 15 s; as many children would take all memory). No delayed
    // loading: nothing is left in /tmp.
    in.exceptions(std::ios::failbit | std::ios::badbit);
    grids = FloatGridReader().read(in, bytes);
  } catch (const std::ios_base::failure&) {
    throw io::InputError(path + ": cannot read the VDB file: it ends before the data it announces");
  } catch (const std::exception& e) {
    throw io::InputError(path + ": cannot read the VDB file: " + e.what());
  }
  std::vector<openvdb::FloatGrid::Ptr> out;
  for (const openvdb::FloatGrid::Ptr& f : grids) {
    if (f->getGridClass() != openvdb::GRID_LEVEL_SET) continue;
    // What a level set is to OpenVDB's ray intersector (which throws otherwise: "only
    // supports uniform voxels!", found by fuzz_vdb) and to a narrow band: cubic voxels of a
    // linear transform, a positive size, the band's half width (the background) positive.
    const std::string grid = path + ": level set \"" + f->getName() + "\"";
    const double voxel = f->voxelSize()[0];
    if (!f->transform().isLinear() || !f->hasUniformVoxels())
      throw io::InputError(grid + " does not have cubic voxels of a linear transform");
    if (!std::isfinite(voxel) || voxel <= 0)
      throw io::InputError(grid + " has voxel size " + io::number(voxel));
    const float band = f->background();
    if (!std::isfinite(band) || band <= 0)
      throw io::InputError(grid + " has background " + io::number(band) +
                           ", not a positive narrow-band width");
    out.push_back(f);
  }
  if (out.empty()) throw io::InputError(path + ": holds no float level set grid");
  return out;
}

namespace detail {
std::size_t gridsEncodedHere() {
  return gGridsEncodedHere;
}
}  // namespace detail

}  // namespace skelmorph::vdb
#if OPENVDB_LIBRARY_MAJOR_VERSION_NUMBER == 10
namespace openvdb {
OPENVDB_USE_VERSION_NAMESPACE
namespace OPENVDB_VERSION_NAME {
namespace io {

void bloscFromStream(std::istream& is, char* data, size_t numBytes) {
  static const ::skelmorph::vdb::ChunkReader original =
      ::skelmorph::vdb::openvdbReader("bloscFromStream");
  ::skelmorph::vdb::checkChunk(is, data, numBytes, true);
  original(is, data, numBytes);
}

void unzipFromStream(std::istream& is, char* data, size_t numBytes) {
  static const ::skelmorph::vdb::ChunkReader original =
      ::skelmorph::vdb::openvdbReader("unzipFromStream");
  ::skelmorph::vdb::checkChunk(is, data, numBytes, false);
  original(is, data, numBytes);
}

}  // namespace io
}  // namespace OPENVDB_VERSION_NAME
}  // namespace openvdb
#endif
