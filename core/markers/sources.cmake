list(APPEND RT_CORE_SOURCES markers/marker_io.cpp markers/candidates.cpp)
