Header header
Goal[] goals
