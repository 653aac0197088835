# The skin library (generalized cylinders, convolution surfaces) lands with issues 3 and 4;
# until then skin::skin is an interface target that forwards morph::morph.
add_library(skin INTERFACE)
add_library(skin::skin ALIAS skin)
target_link_libraries(skin INTERFACE morph::morph)
