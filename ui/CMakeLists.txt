# ui: the piloting window (filled in by the next commit).
