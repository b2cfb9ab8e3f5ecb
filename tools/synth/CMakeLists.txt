# cfdtiles-synth: the OpenFOAM case generator (see tools/synth/README or --help).
