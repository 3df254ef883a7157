list(APPEND RT_CORE_SOURCES pipeline/transfer_pipeline.cpp pipeline/result_check.cpp)
