"""Tasks: observation, reward terms, termination and reset distribution over a batch axis."""
