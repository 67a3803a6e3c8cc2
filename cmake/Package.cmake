# `cpack -G DEB` in the build folder: a Debian package of what cmake/Install.cmake installs,
# under /usr. Its Depends are the Debian 12 packages of the shared libraries the binary links
# (dpkg-shlibdeps reads them off the binary) and the fonts the figures need, so that
# `apt install ./sfsreport_*.deb` on a bare Debian 12 pulls in everything it runs with.
set(SFS_PACKAGE_MAINTAINER "sfsreport developers" CACHE STRING "The Debian package's Maintainer field")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME sfsreport)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_CONTACT "${SFS_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # sfsreport_VERSION_ARCH.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# Read at run time, not linked: DejaVu for every figure's text (render/), Xvfb where no
# OSMesa context can be made (the fallback of docs/design.md §10).
set(CPACK_DEBIAN_PACKAGE_DEPENDS "fonts-dejavu-core")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "xvfb, xauth")
# Validating the JSON outputs (share/sfsreport/scripts/validate_json.py), reading fields.h5,
# running exported LAMMPS decks, viewing the ParaView files.
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3-jsonschema, python3-h5py, lammps, openmpi-bin, paraview")
set(_summary "split-bottom granular flows and the shear-free-sheet picture of their stresses")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${_summary}")
# The long description (CPackDeb indents it and marks its empty lines).
set(CPACK_PACKAGE_DESCRIPTION "sfsreport simulates dense granular flows in split-bottom shear cells with its own DEM \
engine, coarse-grains stresses and velocities, tests the shear-free-sheet picture of Depken et al. (EPL 2007) \
with statistical and systematic errors, renders the paper's figures off-screen and writes JSON and HTML reports.")
if(SFS_NATIVE)
  # -march=native binaries run only on CPUs with the building machine's instruction set.
  string(APPEND CPACK_PACKAGE_DESCRIPTION "\n\nThis build was compiled with -march=native (SFS_NATIVE=ON) and runs only on \
CPUs with the instruction set of the machine that built it; configure with -DSFS_NATIVE=OFF for a portable package.")
  message(STATUS "SFS_NATIVE=ON: a package made from this build runs only on CPUs like this one (-DSFS_NATIVE=OFF for a portable one)")
endif()
include(CPack)
