# packaging: the installed layout of everything that is not a program (configuration, profiles,
# examples, monitoring, documents, manual pages, completion, systemd files) and `make deb`, a
# Debian package made by CPack's DEB generator from that same `cmake --install` tree.
#
# CPack rather than debhelper: the layout is already CMake's install rules (the install test
# checks them), so CPack packages exactly what `cmake --install` gives, with no second list of
# files to keep in step and no debian/ source tree or dpkg-buildpackage run (which would build
# another tree: the package test packages the tree `make test` built). What debhelper would add
# is written here: conffiles, the maintainer scripts, dpkg-shlibdeps (CPACK_DEBIAN_PACKAGE_SHLIBDEPS),
# gzip -9n of the manual pages and the changelog, copyright.

set(uvdose_etc ${CMAKE_INSTALL_FULL_SYSCONFDIR}/uvdose)      # /etc/uvdose for the prefix /usr
set(uvdose_share ${CMAKE_INSTALL_DATADIR}/uvdose)           # relative: under the package's prefix
set(uvdose_full_share ${CMAKE_INSTALL_FULL_DATADIR}/uvdose)
set(uvdose_doc ${CMAKE_INSTALL_DOCDIR})

# The shipped TOML files name the source tree's places in their comments ("see config/examples/",
# "docs/instruments.md"); installed, they name the installed ones, where a reader finds them.
function(uvdose_installed_copy source output)
  file(READ ${source} text)
  string(REPLACE "config/uvdosed.toml" "${uvdose_etc}/uvdosed.toml" text "${text}")
  string(REPLACE "config/examples/" "${uvdose_full_share}/examples/" text "${text}")
  string(REPLACE "config/profiles/" "${uvdose_etc}/profiles/" text "${text}")
  string(REGEX REPLACE "docs/([a-z_]+\\.md)" "${CMAKE_INSTALL_FULL_DOCDIR}/\\1" text "${text}")
  file(WRITE ${output} "${text}")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${source})
endfunction()

set(staged ${CMAKE_CURRENT_BINARY_DIR}/staged)
uvdose_installed_copy(${PROJECT_SOURCE_DIR}/config/uvdosed.toml ${staged}/etc/uvdosed.toml)
file(GLOB profile_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/config/profiles/*.toml)
file(GLOB example_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/config/examples/*)
set(conffiles "${uvdose_etc}/uvdosed.toml\n")
foreach(f IN LISTS profile_sources)
  get_filename_component(name ${f} NAME)
  uvdose_installed_copy(${f} ${staged}/profiles/${name})
  string(APPEND conffiles "${uvdose_etc}/profiles/${name}\n")
endforeach()
foreach(f IN LISTS example_sources)  # TOML and the calibration certificate's CSV: text, commented
  get_filename_component(name ${f} NAME)
  uvdose_installed_copy(${f} ${staged}/examples/${name})
endforeach()

# Configuration: the operator's copy under /etc (conffiles: an upgrade keeps their edits).
install(FILES ${staged}/etc/uvdosed.toml DESTINATION ${uvdose_etc})
install(DIRECTORY ${staged}/profiles DESTINATION ${uvdose_etc})
# The examples name "../profiles/..." beside themselves: the shipped profiles are also kept, as
# shipped, next to them, so every installed example passes --check-config where it is.
install(DIRECTORY ${staged}/examples ${staged}/profiles DESTINATION ${uvdose_share})
# Monitoring: the Prometheus scrape and rules files and the Grafana board (docs/monitoring.md).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/prometheus ${PROJECT_SOURCE_DIR}/config/grafana DESTINATION ${uvdose_share})

# systemd: the unit names /usr/bin and /etc (a package's prefix); an install elsewhere its own paths.
file(READ ${PROJECT_SOURCE_DIR}/systemd/uvdosed.service unit_text)
string(REPLACE "/usr/bin/uvdosed" "${CMAKE_INSTALL_FULL_BINDIR}/uvdosed" unit_text "${unit_text}")
string(REPLACE "/etc/uvdose/" "${uvdose_etc}/" unit_text "${unit_text}")
string(REPLACE "/usr/share/doc/uvdose/" "${CMAKE_INSTALL_FULL_DOCDIR}/" unit_text "${unit_text}")
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/uvdosed.service CONTENT "${unit_text}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/systemd/uvdosed.service)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/uvdosed.service DESTINATION lib/systemd/system)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/uvdose.sysusers DESTINATION lib/sysusers.d RENAME uvdose.conf)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/uvdose.tmpfiles DESTINATION lib/tmpfiles.d RENAME uvdose.conf)

# Every document the README cites, with its pictures.
file(GLOB doc_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${doc_sources} DESTINATION ${uvdose_doc})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/images DESTINATION ${uvdose_doc})
# The synthetic archive samples the documents' commands read (docs/samples/README.md).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/samples DESTINATION ${uvdose_doc})
install(FILES debian/copyright DESTINATION ${uvdose_doc})

# Manual pages and bash completion, printed by the programs from their own option definitions
# (cli/help_export.hpp); uvdosed.toml(5) from the key table of docs/configuration.md. gzip -9n:
# Debian's form (no name or time stamp in the header, so the package is reproducible).
set(man ${CMAKE_CURRENT_BINARY_DIR}/man)
set(generated_pages)
foreach(page uvdose.1 uvdosed.8)
  string(REGEX REPLACE "\\.[0-9]$" "" program ${page})
  add_custom_command(OUTPUT ${man}/${page} ${man}/${page}.gz
    COMMAND ${CMAKE_COMMAND} -E make_directory ${man}
    COMMAND sh -c "\"$1\" --help-man > \"$2.tmp\" && mv \"$2.tmp\" \"$2\" && gzip -9nc \"$2\" > \"$2.gz\"" sh
            $<TARGET_FILE:${program}> ${man}/${page}
    DEPENDS ${program} VERBATIM COMMENT "Manual page ${page} from ${program}'s options")
  list(APPEND generated_pages ${man}/${page}.gz)
endforeach()
add_custom_command(OUTPUT ${man}/uvdosed.toml.5 ${man}/uvdosed.toml.5.gz
  COMMAND ${CMAKE_COMMAND} -DTABLE=${PROJECT_SOURCE_DIR}/docs/configuration.md -DOUTPUT=${man}/uvdosed.toml.5
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/config_page.cmake
  COMMAND sh -c "gzip -9nc \"$1\" > \"$1.gz\"" sh ${man}/uvdosed.toml.5
  DEPENDS ${PROJECT_SOURCE_DIR}/docs/configuration.md ${CMAKE_CURRENT_SOURCE_DIR}/config_page.cmake VERBATIM
  COMMENT "Manual page uvdosed.toml.5 from docs/configuration.md")
list(APPEND generated_pages ${man}/uvdosed.toml.5.gz)
set(completions)
foreach(program uvdose uvdosed)
  add_custom_command(OUTPUT ${man}/${program}.bash
    COMMAND ${CMAKE_COMMAND} -E make_directory ${man}
    COMMAND sh -c "\"$1\" --help-bash-completion > \"$2.tmp\" && mv \"$2.tmp\" \"$2\"" sh
            $<TARGET_FILE:${program}> ${man}/${program}.bash
    DEPENDS ${program} VERBATIM COMMENT "bash completion of ${program}")
  list(APPEND completions ${man}/${program}.bash)
  install(FILES ${man}/${program}.bash DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME ${program})
endforeach()
add_custom_target(uvdose_manuals ALL DEPENDS ${generated_pages} ${completions})
install(FILES ${man}/uvdose.1.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${man}/uvdosed.8.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man8)
install(FILES ${man}/uvdosed.toml.5.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man5)

# The Debian changelog, gzip -9n as Debian wants it.
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/debian)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/debian/changelog.Debian.gz
  COMMAND sh -c "gzip -9nc \"$1\" > \"$2\"" sh ${CMAKE_CURRENT_SOURCE_DIR}/debian/changelog
          ${CMAKE_CURRENT_BINARY_DIR}/debian/changelog.Debian.gz
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/debian/changelog VERBATIM)
add_custom_target(uvdose_debian_changelog ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/debian/changelog.Debian.gz)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/debian/changelog.Debian.gz DESTINATION ${uvdose_doc})

# --- the .deb (CPack DEB) ---
# conffiles: every file under /etc/uvdose, as listed above.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/debian/conffiles "${conffiles}")
configure_file(debian/postinst ${CMAKE_CURRENT_BINARY_DIR}/debian/postinst COPYONLY)
configure_file(debian/postrm ${CMAKE_CURRENT_BINARY_DIR}/debian/postrm COPYONLY)
# A package only makes sense for the prefix /usr: the unit, the conffiles and the dashboard's
# compiled-in place are decided when the tree is configured, not when CPack installs it.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/cpack_checks.cmake
  "if(NOT \"${CMAKE_INSTALL_PREFIX}\" STREQUAL \"/usr\")\n"
  "  message(FATAL_ERROR \"a .deb needs a tree configured with -DCMAKE_INSTALL_PREFIX=/usr (this one: ${CMAKE_INSTALL_PREFIX})\")\n"
  "endif()\n")
set(UVDOSE_DEB_MAINTAINER "uvdose developers <uvdose@example.org>" CACHE STRING "Maintainer field of the .deb")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME uvdose)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
# The /etc destinations are absolute: installed under CPack's staging root through DESTDIR, never
# into the packaging machine's own /etc.
set(CPACK_SET_DESTDIR ON)
set(CPACK_STRIP_FILES TRUE)
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "UV dose on each part of a 3D human body from station measurements")
# The long description, lines under 80 columns; CPack puts the summary above it and indents it.
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "uvdosed reads a meteorological station's erythemal UV radiometers
(serial, Modbus RTU or TCP), closes each minute into a checked record and
computes the dose of every zone of a posed human body for each configured
activity profile, stored in SQLite and served as a dashboard, a JSON API and
Prometheus metrics. uvdose is the command-line tool: the sun's position, the
instruments, the body and its view factors, doses over station archives,
campaigns.")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${UVDOSE_DEB_MAINTAINER}")
# Linked libraries by dpkg-shlibdeps; three.js for the 3D body (without it the body is missing),
# systemd for systemd-sysusers and systemd-tmpfiles in postinst.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libjs-three, systemd")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_CURRENT_BINARY_DIR}/debian/conffiles
    ${CMAKE_CURRENT_BINARY_DIR}/debian/postinst ${CMAKE_CURRENT_BINARY_DIR}/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
set(CPACK_PROJECT_CONFIG_FILE ${CMAKE_CURRENT_BINARY_DIR}/cpack_checks.cmake)
include(CPack)
