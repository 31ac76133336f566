modalfold_add_test(solve_test SOURCES shifted_factorization_test.cpp line_search_test.cpp
  sparse_cholesky_test.cpp)
