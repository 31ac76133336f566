modalfold_add_test(modes_test SOURCES linear_modes_test.cpp mode_threads_test.cpp linear_mode_steps_test.cpp strain_space_mode_test.cpp in_plane_rigid_modes_test.cpp)
# Against analytic plate theory; the analytic reference is the trade-off study's (core types only).
modalfold_add_test(plate_theory_test SOURCES plate_theory_test.cpp ${PROJECT_SOURCE_DIR}/bench/tradeoff/plate_theory.cpp)
# The square cantilever against Leissa's figures; clamped and hinged edges.
modalfold_add_test(cantilever_plate_test SOURCES cantilever_plate_test.cpp ${PROJECT_SOURCE_DIR}/bench/tradeoff/plate_theory.cpp)
