"""What moves: the AU bank (lattices, actions, presets), expressions and tracker files."""
