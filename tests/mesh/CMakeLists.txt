modalfold_add_test(mesh_test SOURCES
  mesh_test_util.cpp
  obj_io_test.cpp
  ply_io_test.cpp
  mesh_io_test.cpp
  mesh_validation_test.cpp
  mesh_topology_test.cpp
  mesh_generators_test.cpp
  nested_grid_test.cpp)
