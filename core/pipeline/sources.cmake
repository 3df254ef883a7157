list(APPEND RT_CORE_SOURCES pipeline/transfer_pipeline.cpp pipeline/unmarked_limbs.cpp pipeline/input_checks.cpp pipeline/result_check.cpp
  pipeline/project_stages.cpp pipeline/stages.cpp)
