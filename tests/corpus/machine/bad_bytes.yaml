name: ÿþ
