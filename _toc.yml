format: jb-book
root: book/intro
parts:
  - caption: The model
    chapters:
      - file: book/validation
      - file: book/sensitivity
  - caption: Controllers
    chapters:
      - file: book/bangbang
      - file: book/pid
  - caption: References
    chapters:
      - file: book/references
