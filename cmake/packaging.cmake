# SPDX-License-Identifier: MIT
# Debian packages (cpack -G DEB in a build tree), one per component group:
#   fixel              component tools (fixel-run, fixel-sim, fixel-bench, the demo scene and meshes) and
#                      deb_fixel (fixel-run.service, /etc/fixel/fixel.toml, the postinst making the user it runs as)
#   libfixel-core-dev  component core_dev (firmware_core's headers, static library, CMake and pkg-config files)
#                      and deb_core_dev
# for the build's target architecture: amd64 natively, arm64 and armhf in the cross builds. Depends comes from the
# binaries' shared libraries (dpkg-shlibdeps); tests/packaging.cmake builds both packages and checks them.
include(GNUInstallDirs)

# The architecture of the binaries, by Debian's name for the build's multiarch triplet (x86_64-linux-gnu: amd64,
# aarch64-linux-gnu: arm64, arm-linux-gnueabihf: armhf). dpkg-architecture warns that no such compiler is CC; the
# answer is right regardless.
execute_process(COMMAND dpkg-architecture -t${CMAKE_LIBRARY_ARCHITECTURE} -qDEB_HOST_ARCH
                OUTPUT_VARIABLE fixel_deb_arch OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT fixel_deb_arch)
  message(STATUS "no Debian architecture for '${CMAKE_LIBRARY_ARCHITECTURE}' (dpkg-architecture is in dpkg-dev): "
                 "no Debian packages")
  return()
endif()

# What only the packages hold, in components deb_fixel and deb_core_dev, which a plain `cmake --install` leaves out
# (EXCLUDE_FROM_ALL): the service's unit and config, which name /usr/bin and /usr/share, the package's prefix
# (bookworm's units from packages live in /lib/systemd/system), and each package's changelog.
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
install(FILES ${PROJECT_SOURCE_DIR}/platform/systemd/fixel-run.service DESTINATION /lib/systemd/system
        COMPONENT deb_fixel EXCLUDE_FROM_ALL)
install(FILES ${PROJECT_SOURCE_DIR}/platform/systemd/fixel.toml DESTINATION /etc/fixel
        COMPONENT deb_fixel EXCLUDE_FROM_ALL)
set(changelog ${CMAKE_CURRENT_LIST_DIR}/packaging/changelog)
file(STRINGS ${changelog} changelog_top LIMIT_COUNT 1)
if(NOT changelog_top MATCHES "^fixel \\(${PROJECT_VERSION}\\) ")
  message(FATAL_ERROR "${changelog}: its first entry is not version ${PROJECT_VERSION}: add one for it")
endif()
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/packaging)
execute_process(COMMAND gzip -9n -c ${changelog} OUTPUT_FILE ${PROJECT_BINARY_DIR}/packaging/changelog.gz
                RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "cannot compress ${changelog} with gzip")
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${changelog})
# Each package's changelog, and its copyright file: the licence.
foreach(package_component fixel:deb_fixel libfixel-core-dev:deb_core_dev)
  string(REPLACE ":" ";" package_component ${package_component})
  list(GET package_component 0 package)
  list(GET package_component 1 component)
  set(doc ${CMAKE_INSTALL_DATAROOTDIR}/doc/${package})
  install(FILES ${PROJECT_BINARY_DIR}/packaging/changelog.gz DESTINATION ${doc} COMPONENT ${component} EXCLUDE_FROM_ALL)
  install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${doc} RENAME copyright COMPONENT ${component}
          EXCLUDE_FROM_ALL)
endforeach()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME fixel)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "Fixel maintainers <maintainers@users.noreply.fixel.example>")
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${fixel_deb_arch})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # NAME_VERSION_ARCH.deb
# busybox's dpkg (the emulated board's, tools/board-vm) unpacks gzip; CPack's default, made explicit.
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)
set(CPACK_STRIP_FILES ON)  # with the build's own strip (the cross one in a cross build)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)  # maintainer scripts 0755, other control files 0644
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL tools deb_fixel core_dev deb_core_dev)
set(CPACK_COMPONENT_TOOLS_GROUP fixel)
set(CPACK_COMPONENT_DEB_FIXEL_GROUP fixel)
set(CPACK_COMPONENT_CORE_DEV_GROUP dev)
set(CPACK_COMPONENT_DEB_CORE_DEV_GROUP dev)

set(CPACK_DEBIAN_FIXEL_PACKAGE_NAME fixel)
set(CPACK_DEBIAN_FIXEL_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_FIXEL_DESCRIPTION
    "fixed-point 3D renderer for small Linux boards: fixel-run and host tools
fixel-run draws a scene with Fixel's fixed-point renderer on the Linux
framebuffer or an SPI panel (ILI9341, ST7789, ST7735R). fixel-run.service runs
it at boot as user fixel with /etc/fixel/fixel.toml (it is not enabled on
installation). fixel-sim renders scenes to PNG, bakes meshes and compares
frames; fixel-bench measures the renderer. A demo scene and test meshes are in
/usr/share/fixel.")
set(CPACK_DEBIAN_FIXEL_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_FIXEL_PACKAGE_DEPENDS adduser)  # the postinst's adduser and addgroup
set(CPACK_DEBIAN_FIXEL_PACKAGE_CONTROL_EXTRA
    ${CMAKE_CURRENT_LIST_DIR}/packaging/postinst ${CMAKE_CURRENT_LIST_DIR}/packaging/conffiles)

set(CPACK_DEBIAN_DEV_PACKAGE_NAME libfixel-core-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEV_DESCRIPTION
    "fixed-point 3D renderer for small devices: firmware_core library
Fixel's firmware_core: a freestanding C++20 fixed-point renderer that
allocates nothing, for microcontrollers and small Linux boards. Headers in
/usr/include/fixel and a static library; find_package(Fixel) gives the CMake
target fixel::core, and pkg-config the module fixel-core.")

# A cross build's libraries are Debian's packages of the target architecture unpacked, not installed, so the dpkg
# database knows none of them. tools/cross/sysroot.sh keeps their shlibs and symbols files in SYSROOT/DEBIAN, and
# unpacks the target's libc6, libstdc++6 and libgcc-s1 (which the cross toolchain's own copies stand in for at
# build time) into SYSROOT/runtime with theirs in SYSROOT/runtime/DEBIAN. Given these folders with -l, dpkg-shlibdeps
# finds each library there, in no installed package, and reads the DEBIAN files of the tree it is in, as for a
# library of a package being built: Depends names the same packages, with the same versions, as natively.
if(CMAKE_CROSSCOMPILING)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS)
  foreach(root ${FIXEL_SYSROOT} ${FIXEL_SYSROOT}/runtime)
    list(APPEND CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS
         ${root}/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE} ${root}/lib/${CMAKE_LIBRARY_ARCHITECTURE})
  endforeach()
  if(NOT EXISTS ${FIXEL_SYSROOT}/DEBIAN/symbols OR NOT EXISTS ${FIXEL_SYSROOT}/runtime/DEBIAN/symbols)
    message(WARNING "${FIXEL_SYSROOT} was made by an older tools/cross/sysroot.sh (no DEBIAN/symbols): the Debian "
                    "packages cannot be given their Depends; remove it and run tools/cross/sysroot.sh again")
  endif()
endif()
set(CPACK_PROJECT_CONFIG_FILE ${CMAKE_CURRENT_LIST_DIR}/packaging/cpack_project_config.cmake)

# What lintian still says of the packages, and why. The deb_lintian test (tests/packaging.cmake) fails on any other
# tag of levels error, warning and info, reading these from build/packaging/lintian-explained.
set(FIXEL_LINTIAN_EXPLAINED
    # The .comment sections (the compiler's name and version), which dh_strip would remove: CPack's strip
    # (CPACK_STRIP_FILES) keeps them in programs and leaves archives alone, so that libfixel_core.a of a
    # RelWithDebInfo build keeps its debug information for those who link it.
    binary-has-unneeded-section static-library-has-unneeded-sections unstripped-static-library
    # The tools document themselves (--help); there are no manual pages yet.
    no-manual-page
    # The 5 MB of meshes in /usr/share/fixel: a separate -data package is not worth it at this size.
    arch-dep-package-has-big-usr-share
    # The project's own compile and link flags, not dpkg-buildflags' hardening set (_FORTIFY_SOURCE, -z now).
    hardening-no-bindnow hardening-no-fortify-functions
    # meshes/README.md describes the meshes beside it.
    package-contains-documentation-outside-usr-share-doc
    # A systemd service only: the boards it is for boot with systemd.
    package-supports-alternative-init-but-no-init.d-script
    # Words lintian reads in machine code: "ment", the tail of the PLY reader's "element" and "comment" stored as
    # immediates (mesh_ply.cpp, x86-64), and "Teh", bytes of arm64 instructions.
    spelling-error-in-binary)
list(JOIN FIXEL_LINTIAN_EXPLAINED "\n" explained)
file(WRITE ${PROJECT_BINARY_DIR}/packaging/lintian-explained "${explained}\n")

include(CPack)
