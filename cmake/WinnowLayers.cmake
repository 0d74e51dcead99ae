# The layers of docs/architecture.md, held by the build itself.
#
# Each folder of src/ is one layer and one CMake target. Its headers are
# included as "<layer>/name.hpp" through an include root of its own,
# build/include-roots/<layer>/, which holds a single link, <layer> -> src/<layer>.
# The root is a PUBLIC include directory of the layer's target, so a target
# sees exactly the roots of itself and of the targets it links: an #include
# of a layer above (or beside) it names a file the compiler cannot find.
# (src/ itself is on no include path.)
function(winnow_layer_includes target layer)
  set(root ${PROJECT_BINARY_DIR}/include-roots/${layer})
  if(NOT EXISTS ${root}/${layer})
    file(MAKE_DIRECTORY ${root})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/src/${layer} ${root}/${layer} SYMBOLIC)
  endif()
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${root}>)
endfunction()

# A layer links only the layers below it: a forbidden direct link stops the
# configuration, naming both (the #include rules are also
# tests/check_layers.py's, which names file and line).
function(winnow_forbid_links target)
  get_target_property(links ${target} LINK_LIBRARIES)
  foreach(forbidden ${ARGN})
    if(forbidden IN_LIST links)
      message(FATAL_ERROR "${target} links ${forbidden}, a layer above it (docs/architecture.md)")
    endif()
  endforeach()
endfunction()
