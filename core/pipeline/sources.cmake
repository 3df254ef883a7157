list(APPEND RT_CORE_SOURCES pipeline/transfer_pipeline.cpp)
