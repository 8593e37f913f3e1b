# Asset generators (not run by the build; their outputs are committed).
