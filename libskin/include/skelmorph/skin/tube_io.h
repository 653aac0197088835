// A tube written straight to a mesh file, never held whole in memory (docs/tubes.md): what
// writeMesh(path, buildTube(curve, options)) writes, byte for byte, without the mesh's arrays
// (about 75 bytes a vertex, 240 MB for a 1e5-point curve of 32 sides).
#pragma once

#include <string>

#include "skelmorph/morph/axes.h"
#include "skelmorph/morph/curve.h"
#include "skelmorph/skin/mesh_io.h"
#include "skelmorph/skin/tube.h"

namespace skelmorph::skin {

/// Sweeps the tube as buildTube does (the same checks and errors first, then
/// options.onTightBend for each tight bend) and writes it to `path` as writeMesh does (any of
/// its formats, the same checks, messages and bytes; options.interrupter polled as the file is
/// written). Each vertex is computed from its ring's frame as the writer encodes it, in
/// parallel; the caps alone are built ahead.
void writeTube(const std::string& path, const morph::Curve& curve, const TubeOptions& options,
               morph::UpAxis up = morph::UpAxis::Z, Precision precision = Precision::Float);

}  // namespace skelmorph::skin
