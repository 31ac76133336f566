modalfold_add_test(model_test SOURCES
  sheet_assembly_test.cpp
  sheet_analytic_test.cpp
  material_test.cpp
  boundary_conditions_test.cpp
  free_lattice_test.cpp
  sheet_building_test.cpp)
