"""One route module per resource: worlds, people, hierarchies, sessions."""
