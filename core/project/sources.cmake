list(APPEND RT_CORE_SOURCES project/project.cpp)
