"""sotlang: a declarative language for stack-of-tasks missions."""
