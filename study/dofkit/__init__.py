"""scrim's depth-of-field study kit: stimuli (camera, contrast rule, features, generator)."""
