# vehicle/ holds four libraries, all in namespace strnav::vehicle with headers in
# strnav/vehicle/: model (geometry, kinematic and dynamic models, the plant, profiles,
# references), control (the tracking controllers, command limits, the path follower,
# the closed loop), sim (world, sensors, scenarios, simulator, bag recording) and
# tuning (the derivative-free search, the open-loop floor).
find_package(yaml-cpp REQUIRED)
add_subdirectory(model)
add_subdirectory(control)
add_subdirectory(sim)
add_subdirectory(tuning)
