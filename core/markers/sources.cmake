list(APPEND RT_CORE_SOURCES markers/marker_io.cpp markers/marker_spread.cpp markers/candidates.cpp markers/suggest_markers.cpp markers/flip_alignment.cpp markers/side_by_side.cpp)
