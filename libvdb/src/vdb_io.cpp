#include "skelmorph/vdb/vdb_io.h"

#include <dlfcn.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <streambuf>
#include <string>
#include <vector>

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <openvdb/io/Archive.h>
#include <openvdb/io/Compression.h>
#include <openvdb/io/DelayedLoadMetadata.h>
#include <openvdb/io/GridDescriptor.h>
#include <openvdb/io/Stream.h>
#include <openvdb/io/io.h>

#define XXH_INLINE_ALL  // Debian's libxxhash-dev, header only: no library to link or export
#include <xxhash.h>

#include "skelmorph/io/atomic_file.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/input.h"
#include "skelmorph/io/text.h"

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

// A grid that writes its leaves as OpenVDB writes them, byte for byte (each leaf's mask and
// compressed values, in the tree's order), but compresses them in parallel first: OpenVDB's
// writer compresses one leaf after another, a serial tenth of `convolve`'s time (issue 24).
// It shares the grid's tree, transform and metadata; the archive asks it for its buffers
// with the stream's per-grid state (compression, background, half floats) set, which each
// chunk's stream copies (copyfmt: the iword and pword slots OpenVDB keeps them in).
template <class GridT>
class ParallelBuffers final : public GridT {
 public:
  explicit ParallelBuffers(GridT& grid) : GridT(grid, openvdb::ShallowCopy()) {}

  void writeBuffers(std::ostream& os) const override {
    if (this->hasMultiPassIO()) return GridT::writeBuffers(os);
    using LeafT = typename GridT::TreeType::LeafNodeType;
    std::vector<const LeafT*> leaves;  // in the order the tree writes them (depth first)
    leaves.reserve(this->tree().leafCount());
    for (auto it = this->tree().cbeginLeaf(); it; ++it)
      leaves.push_back(it.getLeaf());
    const bool toHalf = this->saveFloatAsHalf();
    constexpr std::size_t kLeaves = 64;
    const std::size_t chunks = (leaves.size() + kLeaves - 1) / kLeaves;
    if (chunks == 0) return;
    // A pipeline: chunks encoded in parallel, written in order as they come, at most `tokens`
    // in memory (not the whole grid's bytes). A context of its own: a cancelled caller
    // (another frame of a run failing) must not end it early and leave chunks out of the
    // file. Isolated: a waiting thread runs only this grid's chunks.
    const std::size_t tokens = std::min<std::size_t>(
        chunks, static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()) + 2);
    std::size_t next = 0, written = 0;
    auto source = [&](tbb::flow_control& fc) -> std::size_t {
      if (next == chunks) fc.stop();
      return next++;
    };
    // Chunk c in buffer c mod tokens (written out with chunk c - tokens): the pipeline carries
    // only numbers, none of whose items a cancelled pipeline could leave undestroyed.
    std::vector<std::string> buffers(tokens);
    auto encode = [&](std::size_t c) {
      std::ostringstream out;
      out.copyfmt(os);
      for (std::size_t i = c * kLeaves, end = std::min(leaves.size(), i + kLeaves); i < end; ++i)
        leaves[i]->writeBuffers(out, toHalf);
      buffers[c % tokens] = std::move(out).str();
      return c;
    };
    auto sink = [&](std::size_t c) {
      const std::string& bytes = buffers[c % tokens];
      os.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      ++written;
    };
    tbb::task_group_context own(tbb::task_group_context::isolated);
    tbb::this_task_arena::isolate([&] {
      tbb::parallel_pipeline(
          tokens,
          tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order, source) &
              tbb::make_filter<std::size_t, std::size_t>(tbb::filter_mode::parallel, encode) &
              tbb::make_filter<std::size_t, void>(tbb::filter_mode::serial_in_order, sink),
          own);
    });
    if (written != chunks) throw std::runtime_error("the grid's leaves were not all written");
  }
};

// The grids to hand the archive: float and vector grids (skelmorph's own) as ParallelBuffers.
openvdb::GridCPtrVec withParallelBuffers(const openvdb::GridPtrVec& grids) {
  openvdb::GridCPtrVec out;
  for (const openvdb::GridBase::Ptr& g : grids) {
    if (auto f = openvdb::GridBase::grid<openvdb::FloatGrid>(g))
      out.push_back(std::make_shared<ParallelBuffers<openvdb::FloatGrid>>(*f));
    else if (auto v = openvdb::GridBase::grid<openvdb::Vec3SGrid>(g))
      out.push_back(std::make_shared<ParallelBuffers<openvdb::Vec3SGrid>>(*v));
    else
      out.push_back(g);
  }
  return out;
}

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
  // Encoded by io::Stream (the file format of io::File) straight into an io::AtomicFile:
  // every write checked, the UUID made from the content, synced, renamed into place.
  io::AtomicFile file(path, interrupter);
  HashingFileBuf buffer(file);
  std::ostream os(&buffer);
  os.exceptions(std::ios::badbit);  // a failed write (OutputError) ends the encoding
  try {
    openvdb::io::Stream stream(os);
    if (openvdb::io::Archive::hasBloscCompression())
      stream.setCompression(openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK);
    stream.write(withParallelBuffers(grids));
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
