# The trade-off study's tool (bench/tradeoff): its parts on synthetic studies, no run.
if(MODALFOLD_BUILD_BENCHMARKS AND TARGET modalfold_scene)
  modalfold_add_test(tradeoff_tool_test SOURCES tradeoff_tool_test.cpp LIBS modalfold_tradeoff)
endif()

# The soak's short CI run (bench/soak.cpp): a few clients for a few seconds; fails on an
# unexpected status code or on the daemon's RSS growing more than 10 % over the second half.
if(MODALFOLD_BUILD_BENCHMARKS AND MODALFOLD_BUILD_SERVICE)
  add_test(NAME soak_short COMMAND soak --clients 4 --seconds 6 --check)
  set_tests_properties(soak_short PROPERTIES TIMEOUT 300)
endif()
