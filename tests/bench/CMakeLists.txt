# The trade-off study's tool (bench/tradeoff): its parts on synthetic studies, no run.
if(MODALFOLD_BUILD_BENCHMARKS AND TARGET modalfold_scene)
  modalfold_add_test(tradeoff_tool_test SOURCES tradeoff_tool_test.cpp LIBS modalfold_tradeoff)
endif()
