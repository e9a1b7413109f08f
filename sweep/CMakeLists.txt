# rocksweep_sweep: specs, job ids, the SQLite store, local and MPI execution. Uses engine only.
