// File formats, told from the extension in one place: case-insensitive (".OBJ" is OBJ).
#pragma once

#include <initializer_list>
#include <string>

namespace skelmorph::io {

enum class Format { Unknown, Xyz, Obj, Ply, Off, Stl, Vdb, Exr, Png, Toml, Pc2, Mdd };

/// The format of `path` from its extension, ignoring case; Unknown when none matches.
Format formatOf(const std::string& path);
/// The extension of a format without the dot, lower case ("obj"); "" for Unknown.
const char* extension(Format format);

/// The format of `path`, which must be one of `allowed`; otherwise throws InputError:
/// "PATH: unknown WHAT format '.EXT' (expected .a, .b or .c)".
Format requireFormat(const std::string& path, std::initializer_list<Format> allowed,
                     const std::string& what);

}  // namespace skelmorph::io