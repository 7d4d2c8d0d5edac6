"""flexbeam.model: the beam, its modal basis and integrals, the options, the immutable Model, the base's motion."""
