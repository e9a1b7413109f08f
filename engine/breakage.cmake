# Breakage sources (engine/src/breakage/*.cpp) are added to rocksweep_engine here.
