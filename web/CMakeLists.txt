# Browser viewer for `talon view`: bundles src/viewer.js and three.js into
# one classic script (IIFE) that the C++ side inlines into template.html.
#
# Sets in the parent scope:
#   TALON_VIEWER_TEMPLATE  path of template.html (in the source tree)
#   TALON_VIEWER_BUNDLE    path of the built viewer.bundle.js, or "" when npm
#                          is missing (the viewer is then not available)
# Target: talon_viewer_bundle (ALL).
#
# npm packages are pinned by package-lock.json and installed with `npm ci`
# into this directory's build folder, only when the lock (or package.json)
# changes.

set(TALON_VIEWER_TEMPLATE "${CMAKE_CURRENT_SOURCE_DIR}/template.html" PARENT_SCOPE)

if(NOT TALON_BUILD_VIEWER)
  set(TALON_VIEWER_BUNDLE "" PARENT_SCOPE)
  return()
endif()

find_program(TALON_NPM_EXECUTABLE npm)
if(NOT TALON_NPM_EXECUTABLE)
  message(WARNING "npm not found: the browser viewer bundle will not be built "
                  "and `talon view` is unavailable (install nodejs and npm)")
  set(TALON_VIEWER_BUNDLE "" PARENT_SCOPE)
  return()
endif()

set(_viewer_src "${CMAKE_CURRENT_SOURCE_DIR}")
set(_viewer_bin "${CMAKE_CURRENT_BINARY_DIR}")
set(_viewer_modules_stamp "${_viewer_bin}/node_modules.stamp")
set(_viewer_bundle "${_viewer_bin}/viewer.bundle.js")

add_custom_command(
  OUTPUT "${_viewer_modules_stamp}"
  COMMAND "${CMAKE_COMMAND}" -E copy_if_different
          "${_viewer_src}/package.json" "${_viewer_src}/package-lock.json" "${_viewer_bin}"
  COMMAND "${TALON_NPM_EXECUTABLE}" ci --no-audit --no-fund --loglevel=error
  COMMAND "${CMAKE_COMMAND}" -E touch "${_viewer_modules_stamp}"
  DEPENDS "${_viewer_src}/package.json" "${_viewer_src}/package-lock.json"
  WORKING_DIRECTORY "${_viewer_bin}"
  COMMENT "Installing the viewer's npm packages (npm ci)"
  VERBATIM)

# esbuild resolves bare imports upward from the input file's directory, which
# is the source tree; NODE_PATH points it at the build folder's node_modules.
add_custom_command(
  OUTPUT "${_viewer_bundle}"
  COMMAND "${CMAKE_COMMAND}" -E env "NODE_PATH=${_viewer_bin}/node_modules"
          "${_viewer_bin}/node_modules/.bin/esbuild" "${_viewer_src}/src/viewer.js"
          --bundle --format=iife --minify --log-level=warning
          "--outfile=${_viewer_bundle}"
  DEPENDS "${_viewer_src}/src/viewer.js" "${_viewer_modules_stamp}"
  WORKING_DIRECTORY "${_viewer_bin}"
  COMMENT "Bundling the browser viewer (esbuild)"
  VERBATIM)

add_custom_target(talon_viewer_bundle ALL DEPENDS "${_viewer_bundle}")

set(TALON_VIEWER_BUNDLE "${_viewer_bundle}" PARENT_SCOPE)
