# Each target exports only its own folder. Every project include names its folder
# (`#include "common/model/vehicle.hpp"`), so a target's include directory is a tree of its
# own in the build tree, build/include/<target>/, holding a link to each source folder (or
# file) it exports: build/include/auvsim_model/common/model -> common/model/. A file then
# reaches the folders of the targets it links and no other: including a header of a target not linked is a compile error
# ("fatal error: launcher/run_launcher.hpp: No such file or directory").
#
#   auvsim_include_folders(<target> <PUBLIC|PRIVATE|INTERFACE> <folder or file>...)
#
# One call per target, with everything it exports: links left from an earlier configure that
# are no longer asked for are removed.
function(auvsim_include_folders target scope)
  set(root ${CMAKE_BINARY_DIR}/include/${target})
  set(wanted "")
  foreach(path IN LISTS ARGN)
    set(source ${PROJECT_SOURCE_DIR}/${path})
    if(NOT EXISTS ${source})
      message(FATAL_ERROR "auvsim_include_folders(${target}): ${path} is not in the source tree")
    endif()
    set(link ${root}/${path})
    list(APPEND wanted ${link})
    if(IS_SYMLINK ${link})
      file(READ_SYMLINK ${link} current)
      if(current STREQUAL source)
        continue()
      endif()
      file(REMOVE ${link})  # the link itself, never what it points to
    endif()
    get_filename_component(parent ${link} DIRECTORY)
    file(MAKE_DIRECTORY ${parent})
    file(CREATE_LINK ${source} ${link} SYMBOLIC)
  endforeach()
  # Links are not followed (policy CMP0009): this lists the links, not the source files; an
  # entry is removed only when its folder is really inside build/include/<target>/.
  file(REAL_PATH ${root} root_real)
  file(GLOB_RECURSE existing LIST_DIRECTORIES true ${root}/*)
  foreach(entry IN LISTS existing)
    get_filename_component(parent ${entry} DIRECTORY)
    file(REAL_PATH ${parent} parent_real)
    string(FIND "${parent_real}/" "${root_real}/" at)
    if(IS_SYMLINK ${entry} AND NOT entry IN_LIST wanted AND at EQUAL 0)
      file(REMOVE ${entry})
    endif()
  endforeach()
  target_include_directories(${target} ${scope} ${root})
endfunction()
