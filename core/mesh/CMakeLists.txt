target_sources(modalfold_core PRIVATE
  edge_incidence.cpp
  mesh_topology.cpp
  text_format.cpp
  mesh_builder.cpp
  obj_io.cpp
  ply_header.cpp
  ply_read.cpp
  ply_values.cpp
  ply_write.cpp
  mesh_io.cpp
  face_orientation.cpp
  mesh_validation.cpp
  mesh_generators.cpp
  nested_grid.cpp
  disk_sheet.cpp
  sheet_checks.cpp)
