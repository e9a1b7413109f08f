# rocksweep_results: PSD, relative breakage, charts; reads the store only, never runs the engine.
