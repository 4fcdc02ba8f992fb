// placeholder, replaced as the composite stage lands
