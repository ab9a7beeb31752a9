"""Reports of a run: the paper's figures, key frames and the video."""
