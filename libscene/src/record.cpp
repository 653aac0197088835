#include "skelmorph/scene/record.h"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <sstream>
#include <vector>

#include "skelmorph/io/atomic_file.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/input.h"

#ifndef SKELMORPH_VERSION
#error "SKELMORPH_VERSION must be defined (libscene/CMakeLists.txt)"
#endif

namespace skelmorph::scene {

namespace fs = std::filesystem;

namespace {

constexpr const char* kRecordFolder = ".skelmorph";
constexpr const char* kRecordHeader = "skelmorph record 1";

// A 128-bit hash of a stream of 64-bit words: two independent multiply-rotate lanes, each
// finished with the splitmix64 avalanche. Not cryptographic: it tells apart the scenes that
// made a file, which nobody forges.
class Hash {
 public:
  void word(std::uint64_t w) {
    a_ = rotl((a_ ^ w) * 0x9e3779b97f4a7c15ull, 29);
    b_ = rotl((b_ + w) * 0xc2b2ae3d27d4eb4full, 31) ^ (b_ >> 17);
    ++n_;
  }
  void number(double d) {
    std::uint64_t w;
    std::memcpy(&w, &d, sizeof w);
    word(w);
  }
  void integer(long long v) { word(static_cast<std::uint64_t>(v)); }
  void text(const std::string& t) {
    integer(static_cast<long long>(t.size()));
    for (std::size_t i = 0; i < t.size(); i += 8) {
      std::uint64_t w = 0;
      std::memcpy(&w, t.data() + i, std::min<std::size_t>(8, t.size() - i));
      word(w);
    }
  }
  void field(const morph::ScalarField& f) {
    text("field");
    integer(static_cast<long long>(f.position.size()));
    for (double p : f.position)
      number(p);
    integer(static_cast<long long>(f.value.size()));
    for (double v : f.value)
      number(v);
    integer(static_cast<long long>(f.interp));
  }
  void point(const morph::Vec3& p) {
    number(p.x());
    number(p.y());
    number(p.z());
  }
  std::string hex() const {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(mix(a_ ^ n_)),
                  static_cast<unsigned long long>(mix(b_ + 0x632be59bd9b4e019ull * n_)));
    return buf;
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }
  static std::uint64_t mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  std::uint64_t a_ = 0x243f6a8885a308d3ull, b_ = 0x13198a2e03707344ull, n_ = 0;
};

void skeletonPart(Hash& h, const Skeleton& sk) {
  h.text("skeleton");
  h.integer(static_cast<long long>(sk.keys.size()));
  for (const Key& k : sk.keys) {
    h.number(k.frame);
    h.integer(static_cast<long long>(k.points.size()));
    for (const morph::Vec3& p : k.points)
      h.point(p);
    h.field(k.twist);
  }
  const morph::TimelineOptions& o = sk.options;
  h.integer(o.samples);
  h.integer(static_cast<long long>(o.interp));
  h.integer(static_cast<long long>(o.blend.method));
  h.integer(static_cast<long long>(o.blend.frame));
  h.integer(static_cast<long long>(o.blend.twistMode));
  h.integer(static_cast<long long>(o.blend.roll));
  h.field(o.blend.speed);
  h.integer(sk.parent >= 0 ? 1 : 0);
  h.number(sk.attachAt);
}

void tubePart(Hash& h, const Tube& t) {
  h.text("tube");
  const skin::TubeOptions& o = t.options;
  h.integer(o.profile.size());
  for (const skin::Vec2& p : o.profile.points()) {
    h.number(p.x());
    h.number(p.y());
  }
  h.field(o.radius);
  h.integer(static_cast<long long>(o.caps));
  h.integer(o.capRings);
  h.integer(static_cast<long long>(o.uvUnits));
  h.integer(o.limitRadius ? 1 : 0);
}

void convolutionPart(Hash& h, const Convolution& c) {
  h.text("convolution");
  h.field(c.radius);
  h.number(c.options.voxelSize);
  h.number(c.options.lambda);
  h.number(c.options.halfWidth);
}

void deformPart(Hash& h, const Deform& d) {
  h.text("deform");
  h.text(d.meshDigest);
  h.integer(d.object ? 1 : 0);
  if (d.object) h.text(*d.object);
  h.integer(d.restKey);
  h.integer(static_cast<long long>(d.restPoints.size()));
  for (const morph::Vec3& p : d.restPoints)
    h.point(p);
  h.number(d.options.zone);
  h.number(d.options.falloff);
  h.number(d.options.ambiguity);
  h.integer(static_cast<long long>(d.format));
}

}  // namespace

std::string fileDigest(const std::string& path, std::uintmax_t* bytes) {
  io::InputFile file(path, "mesh");
  std::istream& in = file.stream();
  Hash h;
  std::vector<char> buf(std::size_t(1) << 20);
  std::uintmax_t total = 0;
  while (in) {
    in.read(buf.data(), std::streamsize(buf.size()));
    const std::size_t got = static_cast<std::size_t>(in.gcount());
    if (got == 0) break;
    h.text(std::string(buf.data(), got));
    total += got;
  }
  if (in.bad()) throw io::InputError(path + ": cannot read the mesh file");
  h.integer(static_cast<long long>(total));
  if (bytes) *bytes = total;
  return h.hex();
}

const char* version() {
  return SKELMORPH_VERSION;
}

std::string recordFolder(const std::string& dir) {
  return (fs::path(dir) / kRecordFolder).string();
}

std::string recordPath(const std::string& outputPath) {
  const fs::path p(outputPath);
  return (p.parent_path() / kRecordFolder / (p.filename().string() + ".record")).string();
}

RecordHasher::RecordHasher(const Scene& s) : s_(s) {
  // Parents come before children (scene.h), so a parent's digest is there when needed.
  for (const Skeleton& sk : s.skeletons) {
    Hash h;
    skeletonPart(h, sk);
    if (sk.parent >= 0) h.text(skeleton_[sk.parent]);
    skeleton_.push_back(h.hex());
  }
}

std::string RecordHasher::hash(const Output& o, int frame) const {
  using Kind = Output::Kind;
  Hash h;
  h.text(kRecordHeader);
  h.text(version());
  h.integer(static_cast<long long>(o.kind));
  h.integer(frame);
  h.integer(static_cast<long long>(s_.up));
  switch (o.kind) {
    case Kind::Curve:
      h.text(skeleton_[o.index]);
      h.text(s_.curveFormat);
      break;
    case Kind::TubeMesh: {
      const Tube& t = s_.tubes[o.index];
      h.text(skeleton_[t.skeleton]);
      tubePart(h, t);
      h.text(s_.meshFormat);
      break;
    }
    case Kind::ConvolutionVdb:
    case Kind::ConvolutionMesh: {
      const Convolution& c = s_.convolutions[o.index];
      h.integer(static_cast<long long>(c.skeletons.size()));
      for (int i : c.skeletons)
        h.text(skeleton_[i]);
      convolutionPart(h, c);
      if (o.kind == Kind::ConvolutionVdb) {
        h.number(s_.fps);  // the velocity grid is in world units per second
        h.text(s_.velocity);
      } else {
        h.number(c.adaptivity);
        h.text(s_.meshFormat);
      }
      break;
    }
    case Kind::DeformMesh: {
      const Deform& d = s_.deforms[o.index];
      h.text(skeleton_[d.skeleton]);
      deformPart(h, d);
      // A frame file in another format than the mesh's (`formats`): made anew, PLY's
      // positions in the scene's precision. The input's own: the hash it always had.
      if (!o.ext.empty() && o.ext != io::extension(d.format)) {
        h.text(o.ext);
        h.integer(static_cast<long long>(s_.precision));
      }
      break;
    }
    case Kind::PreviewExr:
    case Kind::PreviewPasses:
    case Kind::PreviewPng: {
      // A render shows every skin; the camera, when not given, is framed on every frame.
      for (const std::string& d : skeleton_)
        h.text(d);
      for (const Tube& t : s_.tubes) {
        h.integer(t.skeleton);
        tubePart(h, t);
      }
      for (const Convolution& c : s_.convolutions) {
        h.integer(static_cast<long long>(c.skeletons.size()));
        for (int i : c.skeletons)
          h.integer(i);
        convolutionPart(h, c);
      }
      for (const Deform& d : s_.deforms) {  // none: the hashes of scenes without them
        h.integer(d.skeleton);
        deformPart(h, d);
      }
      const Preview& p = s_.preview;
      h.integer(p.render.width);
      h.integer(p.render.height);
      h.integer(p.render.samples);
      for (int k = 0; k < 3; ++k)
        h.number(p.render.color[k]);
      h.integer(p.curves ? 1 : 0);
      if (p.camera) {
        h.integer(1);
        h.point(p.camera->position);
        h.point(p.camera->target);
        h.point(p.camera->up);
        h.number(p.camera->fov);
        h.integer(p.camera->orthographic ? 1 : 0);
        h.number(p.camera->height);
      } else {
        h.integer(0);
        h.integer(s_.first);
        h.integer(s_.last);
      }
      break;
    }
  }
  return h.hex();
}

std::string RecordHasher::cacheHash(int tube, io::Format format) const {
  return cacheHash(Output::Kind::TubeMesh, tube, format);
}

std::string RecordHasher::cacheHash(Output::Kind kind, int index, io::Format format) const {
  Hash h;
  h.text(kRecordHeader);
  h.text(version());
  h.text("point cache");
  h.text(io::extension(format));
  h.integer(s_.first);
  h.integer(s_.last);
  if (format == io::Format::Mdd) h.number(s_.fps);
  const Output frameFile{kind, index, "", "", ""};
  for (int f = s_.first; f <= s_.last; ++f)
    h.text(hash(frameFile, f));
  return h.hex();
}

std::string outputHash(const Scene& s, const Output& o, int frame) {
  return RecordHasher(s).hash(o, frame);
}

RecordState recordState(const std::string& outputPath, const std::string& hash) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(outputPath, ec);
  if (ec) return fs::exists(outputPath, ec) ? RecordState::Stale : RecordState::Missing;
  // A record that is not a regular file (a FIFO would block the open for ever) is no record;
  // it is replaced when the file is written again.
  const std::string record = recordPath(outputPath);
  if (!io::isRegularFile(record)) return RecordState::Stale;
  std::unique_ptr<io::InputFile> file;
  try {
    file = std::make_unique<io::InputFile>(record, "record");
  } catch (const io::InputError&) {
    return RecordState::Stale;
  }
  std::istream& in = file->stream();
  std::string header, key, recordVersion, recordHash;
  std::uintmax_t recordSize = 0;
  std::getline(in, header);
  if (header != kRecordHeader) return RecordState::Stale;
  if (!(in >> key >> recordVersion) || key != "version") return RecordState::Stale;
  if (!(in >> key >> recordHash) || key != "hash") return RecordState::Stale;
  if (!(in >> key >> recordSize) || key != "size") return RecordState::Stale;
  const bool match = recordVersion == version() && recordHash == hash && recordSize == size;
  return match ? RecordState::Current : RecordState::Stale;
}

void writeRecord(const std::string& outputPath, const std::string& hash) {
  const std::string folder = fs::path(recordPath(outputPath)).parent_path().string();
  std::error_code ec;
  fs::create_directories(folder, ec);  // several writers may race here: that is fine
  if (!fs::is_directory(folder))
    throw io::OutputError(folder + ": cannot create the record folder" +
                          (ec ? ": " + ec.message() : ""));
  std::ostringstream o;
  o << kRecordHeader << "\nversion " << version() << "\nhash " << hash << "\nsize "
    << fs::file_size(outputPath) << "\n";
  io::writeFileAtomic(recordPath(outputPath), o.str());
}

}  // namespace skelmorph::scene