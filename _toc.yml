format: jb-book
root: book/intro
parts:
  - caption: The model
    chapters:
      - file: book/validation
      - file: book/sensitivity
  - caption: References
    chapters:
      - file: book/references
