# Command-line program; filled in by sim work.
