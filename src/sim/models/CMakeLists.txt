# Noise streams, the sensor models and Dryden turbulence: what a scenario configures and a flight runs.
bioquad_sim_room(models SOURCES noise.cpp sensors.cpp turbulence.cpp PUBLIC bioquad::bioquad)
