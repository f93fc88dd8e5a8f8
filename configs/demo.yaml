# tograsp demo: every built stage at small scale. Relative paths are relative to this file.
objects:
  per_category: 10        # procedural objects per category (bottle, knife, spoon)
  sheet_columns: 10
