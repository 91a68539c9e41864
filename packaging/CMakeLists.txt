# What `cmake --install` puts where, and the Debian package (`cpack -G DEB` or the `package`
# target). Layout under the prefix:
#   bin/armtrack
#   share/armtrack/web/                    the viewer (index.html, viewer.js, style.css)
#   share/armtrack/node_modules/three/     three.js: build/three.module.js (what viewer.js imports)
#   share/armtrack/node_modules/uplot/     uPlot: dist/ ESM + CSS (viewer), IIFE (HTML reports)
#   share/doc/armtrack/                    README.md, docs/*.md
#   lib/systemd/user/armtrack.service      `armtrack serve` as a systemd user service
# share/armtrack/ mirrors the source tree, so core/data_path.cpp finds the same relative paths
# (web/, node_modules/…) beside an installed executable as in the clone; the server maps
# /vendor/three/ to node_modules/three/ and /vendor/uplot/ to node_modules/uplot/dist/.
set(_data "${CMAKE_INSTALL_DATADIR}/armtrack")
set(_modules "${PROJECT_SOURCE_DIR}/node_modules")
if(NOT EXISTS "${_modules}/three/build/three.module.js" OR NOT EXISTS "${_modules}/uplot/dist")
  message(WARNING "node_modules/three or node_modules/uplot missing (scripts/setup runs npm): "
    "`cmake --install` will fail")
endif()

install(DIRECTORY "${PROJECT_SOURCE_DIR}/web/" DESTINATION "${_data}/web")
# Only the files the pages import (tests/integration/install_test.sh fetches every /vendor/ URL
# named in web/ from the installed copy) and the libraries' licences.
install(FILES "${_modules}/three/build/three.module.js" DESTINATION "${_data}/node_modules/three/build")
install(FILES "${_modules}/three/LICENSE" "${_modules}/three/package.json"
  DESTINATION "${_data}/node_modules/three")
install(FILES "${_modules}/uplot/dist/uPlot.esm.js" "${_modules}/uplot/dist/uPlot.min.css"
  "${_modules}/uplot/dist/uPlot.iife.min.js" DESTINATION "${_data}/node_modules/uplot/dist")
install(FILES "${_modules}/uplot/LICENSE" "${_modules}/uplot/package.json"
  DESTINATION "${_data}/node_modules/uplot")

file(GLOB _docs "${PROJECT_SOURCE_DIR}/docs/*.md")
install(FILES "${PROJECT_SOURCE_DIR}/README.md" ${_docs} DESTINATION "${CMAKE_INSTALL_DOCDIR}")

# The unit's ExecStart needs the absolute path of the executable, known only at install time
# (`cmake --install --prefix P`, or /usr inside cpack), so the unit is configured then. Units go
# to lib/ also where libraries go to a multiarch lib/<triplet>/ (systemd looks in lib/systemd/user).
set(_unit_dir "lib/systemd/user")
install(CODE "
  set(_unit \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${_unit_dir}/armtrack.service\")
  set(ARMTRACK_EXECUTABLE \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}/armtrack\")
  set(ARMTRACK_DOC_DIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DOCDIR}\")
  message(STATUS \"Installing: \${_unit}\")
  configure_file(\"${CMAKE_CURRENT_SOURCE_DIR}/systemd/armtrack.service.in\" \"\${_unit}\" @ONLY)
  list(APPEND CMAKE_INSTALL_MANIFEST_FILES \"\${_unit}\")
")

# ---- Debian package: armtrack_<version>_<arch>.deb installing to /usr, its Depends computed by
# dpkg-shlibdeps from the libraries the executable links.
set(ARMTRACK_PACKAGE_MAINTAINER "armtrack maintainers <maintainers@users.noreply.armtrack.example>"
  CACHE STRING "Maintainer field of the Debian package")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME armtrack)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_CONTACT "${ARMTRACK_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "tracks a prosthetic arm (two IMUs and a hook-cable sensor) for VR rehabilitation")
# Debian's extended description, under the summary line (cpack indents it).
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "armtrack reads the sensor board of a body-powered arm prosthesis over a serial
link, estimates the pose of the upper arm, forearm and split hook, and serves a
live 3-D viewer to the browser (three.js and uPlot bundled), with OSC/VMC and
MQTT outputs for VR engines. Also: recording, calibration, Allan-deviation
noise analysis and an emulated sensor board (armtrack demo).")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "xdg-utils, mosquitto")
# Staged with DESTDIR and the real prefix /usr, so the unit's ExecStart says /usr/bin/armtrack.
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_SET_DESTDIR ON)
set(CPACK_STRIP_FILES ON)
include(CPack)
