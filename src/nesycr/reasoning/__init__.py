"""reasoning layer: the neural side of NeSyCR behind one protocol."""
