// placeholder, replaced as the render stage lands
