# CPack: two .debs from the install components of cmake/install.cmake.
#   modalfold      modalfoldd, modalfold, the systemd unit, /etc/default/modalfoldd. Depends:
#                  the shared libraries the programs link, found by dpkg-shlibdeps.
#   modalfold-dev  the client library, its headers, the CMake and pkg-config files. Depends:
#                  the -dev packages the headers, the static libraries and gRPC's CMake package
#                  need (listed: a static library gives dpkg-shlibdeps nothing to read).
# Always packaged for the /usr prefix, whatever the build's own: paths inside the packages
# follow Debian's layout (unit in /usr/lib/systemd/system, settings in /etc/default).
#   cmake --build build && cpack --config build/CPackConfig.cmake -B build/packages
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME modalfold)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "modalfold maintainers <modalfold@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Modal Folding simulation service over gRPC")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL Runtime Development)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)

set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME modalfold)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION science)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION
    "Modal Folding simulation daemon and CLI\nmodalfoldd serves the modalfold.v1 gRPC API (with health and reflection);\nmodalfold is its command-line client, with an in-process server of its own.")
# conffiles: dpkg keeps a site's edits of the settings on upgrade; postinst makes the token
# the unit loads (LoadCredential= fails the start without it).
configure_file(${CMAKE_CURRENT_LIST_DIR}/debian/conffiles ${CMAKE_BINARY_DIR}/debian/conffiles COPYONLY)
configure_file(${CMAKE_CURRENT_LIST_DIR}/debian/postinst ${CMAKE_BINARY_DIR}/debian/postinst COPYONLY)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_EXTRA
    ${CMAKE_BINARY_DIR}/debian/conffiles ${CMAKE_BINARY_DIR}/debian/postinst)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_STRICT_PERMISSION ON)

set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_NAME modalfold-dev)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SECTION libdevel)
# gRPC's CMake package checks that its grpc_cpp_plugin exists (protobuf-compiler-grpc).
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS "libgrpc++-dev, libprotobuf-dev, protobuf-compiler-grpc")
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_RECOMMENDS "modalfold")
set(CPACK_COMPONENT_DEVELOPMENT_DESCRIPTION
    "Modal Folding simulation service: C++ client library\nfind_package(modalfold CONFIG) gives modalfold::client (or pkg-config modalfold):\ntyped calls of the modalfold.v1 gRPC API; headers, generated proto code and .proto files.")

include(CPack)
