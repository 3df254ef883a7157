list(APPEND RT_CORE_SOURCES pipeline/transfer_pipeline.cpp)
list(APPEND RT_CORE_SOURCES pipeline/correspondence_placeholder.cpp)  # TEMPORARY, see file
