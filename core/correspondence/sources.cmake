list(APPEND RT_CORE_SOURCES correspondence/correspondence.cpp correspondence/closest_point.cpp correspondence/fit_solver.cpp)
