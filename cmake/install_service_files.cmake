# Install-time part of cmake/install.cmake (install(SCRIPT)): CMAKE_INSTALL_PREFIX is the
# prefix being installed to (`--prefix`, or CPack's), DESTDIR is honoured by file(INSTALL).
# Installs deploy/modalfoldd.service with its paths pointed into that prefix, and
# deploy/modalfoldd.default as <etc>/default/modalfoldd, where <etc> is /etc for the /usr
# prefix (as Debian places it) and <prefix>/etc otherwise.
set(prefix "${CMAKE_INSTALL_PREFIX}")
if(prefix STREQUAL "/usr")
  set(etc_dir "/etc")
else()
  set(etc_dir "${prefix}/etc")
endif()

file(READ "${MODALFOLD_SOURCE_DIR}/deploy/modalfoldd.service" unit)
foreach(path IN ITEMS "/usr/local/bin/modalfoldd" "/etc/default/modalfoldd")
  string(FIND "${unit}" "${path}" found)
  if(found EQUAL -1)
    message(FATAL_ERROR "deploy/modalfoldd.service no longer names ${path}: update ${CMAKE_CURRENT_LIST_FILE}")
  endif()
endforeach()
string(REPLACE "/usr/local/bin/modalfoldd" "${prefix}/${MODALFOLD_BINDIR}/modalfoldd" unit "${unit}")
string(REPLACE "/etc/default/modalfoldd" "${etc_dir}/default/modalfoldd" unit "${unit}")

# One staging folder per destination: an install and a cpack may run at once (tests/install).
string(MD5 destination "$ENV{DESTDIR}${prefix}")
set(staged "${MODALFOLD_BINARY_DIR}/service-files/${destination}")
file(WRITE "${staged}/modalfoldd.service" "${unit}")
file(INSTALL "${staged}/modalfoldd.service" DESTINATION "${prefix}/lib/systemd/system"
     FILE_PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
file(INSTALL "${MODALFOLD_SOURCE_DIR}/deploy/modalfoldd.default" DESTINATION "${etc_dir}/default"
     RENAME modalfoldd FILE_PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
